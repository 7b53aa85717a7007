#!/bin/bash
# run-vm.sh HWCAPTURE WORKDIR RESULTS [STATIOND STATION HWFRAME SOURCE_DIR]
#   - hardware-in-VM test of capture/ (and, with the last four, of stationd).
#
# Boots Debian's own kernel under qemu with real virtual drivers, as
# ../shared/hwemu/recipe.sh showed: vivid (in Debian's kernel),
# v4l2loopback, vimc and gpio-sim (built here from Debian's kernel source
# and v4l2loopback-dkms, which Debian's config leaves out). Inside, the
# test program HWCAPTURE (tests/hw/hwcapture.c, linked with our capture
# library) drives the projector on a gpio-sim line while its `vproj` mode
# feeds v4l2loopback with the dot or the ambient frame according to that
# line, runs the acquisition sequence through our V4L2 backend, checks
# debounce on gpio-sim edge events, negotiates formats on vivid and grabs
# from vimc through our libcamera backend.
#
# With STATIOND, STATION, HWFRAME and SOURCE_DIR, the case
# hw.stationd_capture too: on the host, `station calibrate` makes a
# calibration from fixtures/calib/std, `station capture --replay` runs the
# pipeline on fixtures/scans/adolescent-normal (the reference), and hwframe
# turns that scan's two PNGs into raw GREY frames. In the guest, `hwcapture
# vprojraw` feeds those frames into a second v4l2loopback node according to
# gpio-sim line 4, stationd runs with camera.backend = v4l2 on that node and
# projector.backend = gpio on that line (data on tmpfs), `station capture`
# asks it for a visit over its socket, and the visit's A comes back on the
# serial console (each line prefixed, with its md5). The guest's A must
# hold the reference's points: same count and order, coordinates within
# 1e-6 mm. stationd and station bring OpenCV's libraries (all that ldd
# lists, about 180 MB) into the initramfs; the VM gets 3 GB.
#
# Writes one "PASS|FAIL case [reason]" line per case to RESULTS.
# Exit: 0 when the guest ran (whatever the cases said: hw.<case> tests
# read RESULTS), 77 when the VM cannot be built or started here (missing
# tools, no Debian kernel packages reachable, qemu fails): never a pass.
# Downloads (apt-get download, no install) and module builds are cached
# in WORKDIR; a warm run takes two to three minutes under TCG (the
# stationd case about a minute of it: OpenCV in the initramfs, the capture).
set -euo pipefail
[ $# = 3 ] || [ $# = 7 ] || { echo "usage: $0 HWCAPTURE WORKDIR RESULTS [STATIOND STATION HWFRAME SOURCE_DIR]" >&2; exit 2; }
mkdir -p "$2" "$(dirname "$3")"
BIN=$(readlink -f "$1") W=$(readlink -f "$2") RESULTS=$(readlink -f "$3")
STATIOND= STATION= HWFRAME= SRC=
[ $# = 7 ] && { STATIOND=$(readlink -f "$4") STATION=$(readlink -f "$5") HWFRAME=$(readlink -f "$6") SRC=$(readlink -f "$7"); }
ACCEL=${ACCEL:-auto}
GUEST_TIMEOUT=${GUEST_TIMEOUT:-300}
T0=$(date +%s)
stamp() { echo "[hw +$(( $(date +%s) - T0 ))s] $*"; }
skip() { echo "SKIP: $*"; rm -f "$RESULTS"; exit 77; }
rm -f "$RESULTS"

for t in qemu-system-x86_64 busybox apt-get apt-cache dpkg depmod modprobe cpio zstd xz make gcc ldd timeout; do
  command -v "$t" >/dev/null 2>&1 || [ -x "/usr/bin/$t" ] || [ -x "/sbin/$t" ] || skip "$t not installed (see scripts/debian-packages.txt)"
done
BUSYBOX=$(command -v busybox)
{ ldd "$BUSYBOX" 2>&1 || true; } | grep -q 'not a dynamic' || skip "$BUSYBOX is not static (busybox-static missing)"
LCDIR=/usr/lib/x86_64-linux-gnu/libcamera
ls "$LCDIR"/ipa_vimc.so >/dev/null 2>&1 || skip "libcamera-ipa (vimc IPA) not installed"
[ -x "$BIN" ] || skip "no test program $BIN"
mkdir -p "$W"/{debs,kernel,hdr,src,guest,out}
cd "$W"

############ kernel image, headers, source (extracted, never installed) ############
KPKG=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
[ -n "$KPKG" ] || skip "apt-cache knows no linux-image-amd64"
KV=${KPKG#linux-image-}
KVER=$(apt-cache show "$KPKG" | awk '/^Version:/{print $2; exit}')
KMM=$(echo "$KV" | cut -d. -f1,2)
KABI=${KV%-amd64}
stamp "kernel $KPKG ($KVER)"
(cd debs
 for p in "$KPKG" "linux-headers-$KV" "linux-headers-$KABI-common" "linux-kbuild-$KMM=$KVER" \
          "linux-source-$KMM=$KVER" v4l2loopback-dkms udev; do
   n=${p%%=*}; ls "${n}"_*.deb >/dev/null 2>&1 || apt-get download -qq "$p" >/dev/null 2>&1 || true
 done)
for p in "$KPKG" "linux-headers-$KV" "linux-headers-$KABI-common" "linux-kbuild-$KMM" "linux-source-$KMM" v4l2loopback-dkms udev; do
  ls debs/"$p"_*.deb >/dev/null 2>&1 || skip "could not download $p (no Debian mirror reachable?)"
done
[ -f "kernel/boot/vmlinuz-$KV" ] || dpkg -x debs/"$KPKG"_*.deb kernel
EXTRA=kernel/lib/modules/$KV/extra
if [ ! -f "$EXTRA/.built" ]; then
  stamp "building gpio-sim, irq_sim, vimc, v4l2loopback against linux-headers-$KV"
  for p in "linux-headers-$KV" "linux-headers-$KABI-common" "linux-kbuild-$KMM"; do dpkg -x debs/"$p"_*.deb hdr; done
  H=$W/hdr/usr/src/linux-headers-$KV
  sed -i "s#^include /usr/src/#include $W/hdr/usr/src/#" "$H/Makefile"
  S=$W/src/linux-source-$KMM
  [ -d "$S/drivers/gpio" ] || { dpkg -x debs/linux-source-"$KMM"_*.deb src
    tar -C src -xJf "src/usr/src/linux-source-$KMM.tar.xz" "linux-source-$KMM/drivers/gpio" \
        "linux-source-$KMM/drivers/media/test-drivers/vimc" "linux-source-$KMM/kernel/irq/irq_sim.c"; }
  rm -rf oot; mkdir -p oot/gpio oot/vimc oot/v4l2loopback
  cp "$S"/drivers/gpio/{gpio-sim.c,gpiolib.h} oot/gpio/
  # CONFIG_IRQ_SIM is off in Debian's config: irq_sim.c as its own module;
  # irq_to_desc() is not exported, generic_handle_irq() is the exported equivalent.
  cp "$S/kernel/irq/irq_sim.c" oot/gpio/irq_sim_core.c
  sed -i 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_irq(irqnum);/' oot/gpio/irq_sim_core.c
  grep -q 'generic_handle_irq(irqnum);' oot/gpio/irq_sim_core.c || skip "irq_sim patch does not apply to this kernel"
  printf '#include <linux/module.h>\nMODULE_LICENSE("GPL");\n' > oot/gpio/irq_sim_mod.c
  printf 'obj-m += irq_sim.o gpio-sim.o\nirq_sim-y := irq_sim_core.o irq_sim_mod.o\n' > oot/gpio/Kbuild
  cp "$S"/drivers/media/test-drivers/vimc/*.[ch] oot/vimc/
  printf 'obj-m += vimc.o\nvimc-y := vimc-core.o vimc-common.o vimc-streamer.o vimc-capture.o vimc-debayer.o vimc-scaler.o vimc-sensor.o vimc-lens.o\n' > oot/vimc/Kbuild
  rm -rf v4l2lbx; dpkg -x debs/v4l2loopback-dkms_*.deb v4l2lbx; cp v4l2lbx/usr/src/v4l2loopback-*/* oot/v4l2loopback/
  for d in gpio vimc v4l2loopback; do
    make -s -j2 -C "$H" M="$W/oot/$d" modules 2>&1 | grep -v 'Skipping BTF generation' || true
  done
  mkdir -p "$EXTRA"
  cp oot/gpio/{irq_sim,gpio-sim}.ko oot/vimc/vimc.ko oot/v4l2loopback/v4l2loopback.ko "$EXTRA/" || skip "module build failed"
  depmod -b kernel "$KV"
  touch "$EXTRA/.built"
fi
[ -d udevx ] || dpkg -x debs/udev_*.deb udevx

############ stationd case: host side (calibration, reference, raw frames) ############
# ST_FAIL: why the case cannot run (reported as its FAIL line after the boot).
ST=$W/station ST_FAIL= ST_ON=
station_conf() { # CAMERA-AND-PROJECTOR-LINES CALIBRATION DATA_DIR
  printf '[station]\nname = hw-vm\ndata_dir = %s\ncalibration = %s\n' "$3" "$2"
  printf '[control]\nsocket = %s/stationd.sock\n' "$3"
  printf '%b' "$1"
}
if [ -n "$STATIOND" ]; then
  ST_ON=1
  SCAN=$SRC/fixtures/scans/adolescent-normal
  rm -rf "$ST"; mkdir -p "$ST/guest" "$ST/ref"
  stamp "stationd case: calibration and reference replay on the host"
  if ! "$STATION" calibrate station "$SRC/fixtures/calib/std" -o "$ST/guest/calib.yml" > "$ST/calibrate.log" 2>&1; then
    ST_FAIL="host: station calibrate station fixtures/calib/std failed: $(tail -n 1 "$ST/calibrate.log")"
  elif ! "$HWFRAME" "$SCAN/ambient.png" "$ST/guest/ambient.raw" > "$ST/guest/size" 2> "$ST/hwframe.log" ||
       ! "$HWFRAME" "$SCAN/dots.png" "$ST/guest/dots.raw" > "$ST/size.dots" 2>> "$ST/hwframe.log" ||
       ! cmp -s "$ST/guest/size" "$ST/size.dots"; then
    ST_FAIL="host: raw frames: $(tail -n 1 "$ST/hwframe.log")"
  else
    read -r FW FH < "$ST/guest/size"
    station_conf "[camera]\nbackend = replay\nreplay_dir = $SCAN\n[projector]\nbackend = simulated\n" \
      "$ST/guest/calib.yml" "$ST/ref/data" > "$ST/host.conf"
    # the guest: the same pipeline, real drivers; slow TCG, so generous times
    station_conf "[camera]\nbackend = v4l2\ndevice = /dev/video21\nwidth = $FW\nheight = $FH\nframe_timeout_ms = 20000\n[projector]\nbackend = gpio\nchip = station-sim\nline = 4\nmax_on_ms = 5000\n" \
      /st/calib.yml /tmp/st/data > "$ST/guest/station.conf"
    if ! REF=$("$STATION" capture --replay "$SCAN" --config "$ST/host.conf" --patient REF 2> "$ST/ref.log") ||
       [ ! -s "$REF/A" ]; then
      ST_FAIL="host: station capture --replay failed: $(tail -n 1 "$ST/ref.log")"
    else
      cp "$REF/A" "$ST/ref-A"
      stamp "reference: $(wc -l < "$ST/ref-A") points from the replay of $SCAN ($FW x $FH)"
    fi
  fi
  [ -z "$ST_FAIL" ] || echo "stationd case: $ST_FAIL"
fi

############ guest PID 1 ############
cat > guest/init <<'GUEST'
#!/bin/sh
PATH=/bin:/sbin:/usr/bin:/usr/sbin; export PATH
mount -t proc proc /proc; mount -t sysfs sysfs /sys; mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /dev/shm /tmp /run; mount -t tmpfs tmpfs /tmp; mount -t tmpfs tmpfs /run; mount -t tmpfs tmpfs /dev/shm
mount -t debugfs debugfs /sys/kernel/debug
export HOME=/tmp LIBCAMERA_LOG_LEVELS='*:ERROR'
echo "HWCAP-BOOT kernel=$(uname -r) uptime=$(cut -d' ' -f1 /proc/uptime)s"
/lib/systemd/systemd-udevd --daemon --resolve-names=never 2>/dev/null && udevadm trigger --action=add >/dev/null 2>&1
settle() { udevadm settle --timeout=20 2>/dev/null; }
node_by_name() { for d in /sys/class/video4linux/video*; do [ "$(cat $d/name)" = "$1" ] && { echo /dev/${d##*/}; return 0; }; done; return 1; }
modprobe vivid n_devs=1 || echo "HW-RESULT FAIL hw.vivid_formats: modprobe vivid"
modprobe v4l2loopback devices=2 video_nr=20,21 card_label=station-loop,station-vm exclusive_caps=1,1 || echo "HW-RESULT FAIL hw.v4l2loopback_sequence: modprobe v4l2loopback"
modprobe vimc || echo "HW-RESULT FAIL hw.libcamera_vimc: modprobe vimc"
modprobe gpio-sim || echo "HW-RESULT FAIL hw.gpio_watchdog: modprobe gpio-sim"
settle
mount -t configfs configfs /sys/kernel/config
C=/sys/kernel/config/gpio-sim/chip0
mkdir $C $C/bank0 && echo 8 > $C/bank0/num_lines && echo station-sim > $C/bank0/label && \
  mkdir $C/bank0/line0 && echo projector-en > $C/bank0/line0/name && echo 1 > $C/live
DEV=$(cat $C/dev_name); CHIP=$(cat $C/bank0/chip_name); SYS=/sys/devices/platform/$DEV/$CHIP
VID=$(node_by_name vivid-000-vid-cap)
echo "gpio-sim $CHIP at $SYS; vivid $VID; loopback /dev/video20"
hwcapture vproj /dev/video20 $SYS/sim_gpio0/value 320 240 20 & vp=$!
sleep 1
hwcapture seq /dev/video20 $CHIP $SYS 320 240
hwcapture stall /dev/video20 $CHIP $SYS 320 240 $vp
kill -CONT $vp 2>/dev/null; kill $vp 2>/dev/null; wait $vp 2>/dev/null
hwcapture trigger $CHIP $SYS
hwcapture formats "$VID"
hwcapture vproj /dev/video20 $SYS/sim_gpio0/value 320 240 20 & vp=$!
sleep 1
hwcapture devices
kill $vp 2>/dev/null; wait $vp 2>/dev/null
hwcapture libcam
hwcapture unplug "$VID" /sys/bus/platform/drivers/vivid/unbind vivid.0
if [ -x /usr/bin/stationd ]; then
  # stationd on v4l2loopback (fed by the virtual projector) and gpio-sim line 4
  echo "HWCAP-STATIOND uptime=$(cut -d' ' -f1 /proc/uptime)s"
  stf=0
  st_fail() { [ $stf = 1 ] || echo "HW-RESULT FAIL hw.stationd_capture: $*"; stf=1; }
  V=$SYS/sim_gpio4/value
  read -r FW FH < /st/size
  hwcapture vprojraw /dev/video21 $V /st/ambient.raw /st/dots.raw $FW $FH 50 & vp=$!
  mkdir -p /tmp/st/data
  sleep 2
  if ! stationd -c /st/station.conf -t > /tmp/st/check.log 2>&1; then
    st_fail "stationd -t: $(tail -n 2 /tmp/st/check.log | tr '\n' ' ')"
  else
    stationd -c /st/station.conf 2> /tmp/st/stationd.log & sd=$!
    n=0; while [ ! -S /tmp/st/data/stationd.sock ] && [ $n -lt 120 ] && kill -0 $sd 2>/dev/null; do sleep 1; n=$((n+1)); done
    echo "  stationd up after ${n}s"
    visit=$(station capture --config /st/station.conf --patient VM1 --timeout 150 2> /tmp/st/capture.err); rc=$?
    sed 's/^/  capture: /' /tmp/st/capture.err
    if [ $rc != 0 ] || [ ! -f "$visit/A" ]; then
      st_fail "station capture: exit $rc: $(tail -n 1 /tmp/st/capture.err)"
    elif [ "$(cat $V)" != 0 ]; then
      st_fail "the projector line is on after the capture"
    else
      echo "HWST-A-BEGIN uptime=$(cut -d' ' -f1 /proc/uptime)s"
      sed 's/^/HWST-A /' "$visit/A"
      echo "HWST-A-END $(wc -l < "$visit/A") $(md5sum < "$visit/A" | cut -d' ' -f1)"
      echo "  A sent, uptime=$(cut -d' ' -f1 /proc/uptime)s"
    fi
    kill -TERM $sd; wait $sd; src=$?
    echo "  stationd stopped, uptime=$(cut -d' ' -f1 /proc/uptime)s"
    sed 's/^/  stationd: /' /tmp/st/stationd.log | tail -n 12
    [ $src = 0 ] || st_fail "stationd exit status $src after SIGTERM"
    [ "$(cat $V)" = 0 ] || st_fail "the projector line is on after stationd stopped"
  fi
  kill $vp 2>/dev/null; wait $vp 2>/dev/null
fi
echo "HWCAP-DONE uptime=$(cut -d' ' -f1 /proc/uptime)s"
dmesg | grep -iE 'BUG|Oops|WARNING' | head -5
sync; poweroff -f
GUEST
chmod +x guest/init

############ initramfs ############
stamp "initramfs"
R=$W/rootfs; rm -rf "$R"; mkdir -p "$R"/{bin,sbin,usr/bin,usr/sbin,lib,lib64,proc,sys,dev,tmp,run,etc,var}
cp "$BUSYBOX" "$R/bin/busybox"
for a in $("$BUSYBOX" --list); do [ -e "$R/bin/$a" ] || ln -s busybox "$R/bin/$a"; done
copy_with_libs() {
  local f=$1 dst=$2
  mkdir -p "$R$(dirname "$dst")"; cp -L "$f" "$R$dst"
  { ldd "$f" 2>/dev/null || true; } | awk '/=> \//{print $3} /^[ \t]*\//{print $1}' | while read -r l; do
    [ -e "$R$l" ] || { mkdir -p "$R$(dirname "$l")"; cp -L "$l" "$R$l"; }
  done
}
copy_with_libs "$BIN" /usr/bin/hwcapture
if [ -n "$ST_ON" ] && [ -z "$ST_FAIL" ]; then
  copy_with_libs "$STATIOND" /usr/bin/stationd
  copy_with_libs "$STATION" /usr/bin/station
  strip "$R/usr/bin/stationd" "$R/usr/bin/station" 2>/dev/null || true
  mkdir -p "$R/st"; cp "$ST"/guest/* "$R/st/"
fi
for f in "$LCDIR"/*; do [ -f "$f" ] && copy_with_libs "$f" "$f"; done
mkdir -p "$R/usr/share"; cp -a /usr/share/libcamera "$R/usr/share/"
cp -L /lib64/ld-linux-x86-64.so.2 "$R/lib64/"
copy_with_libs "$W/udevx/bin/udevadm" /bin/udevadm
mkdir -p "$R/lib/systemd" "$R/lib/udev/rules.d"; ln -sf /bin/udevadm "$R/lib/systemd/systemd-udevd"
for h in "$W"/udevx/lib/udev/*_id; do copy_with_libs "$h" "/lib/udev/$(basename "$h")"; done
cp "$W"/udevx/lib/udev/rules.d/{50-udev-default,60-persistent-v4l,80-drivers}.rules "$R/lib/udev/rules.d/"
mkdir -p "$R/lib/modules/$KV"
for m in vivid vimc v4l2loopback gpio-sim configfs; do
  modprobe -d "$W/kernel" -S "$KV" --show-depends "$m" | awk '$1=="insmod"{print $2}'
done | sort -u | while read -r ko; do rel=${ko#$W/kernel}; mkdir -p "$R$(dirname "$rel")"; cp "$ko" "$R$rel"; done
cp "$W/kernel/lib/modules/$KV"/modules.{order,builtin,builtin.modinfo} "$R/lib/modules/$KV/"
depmod -b "$R" "$KV"
stamp "rootfs $(du -sm "$R" | cut -f1) MB"
cp guest/init "$R/init"
echo "root:x:0:0:root:/tmp:/bin/sh" > "$R/etc/passwd"
(cd "$R" && find . -print0 | cpio --null -o -H newc --quiet) | zstd -q -T0 -3 -f -o "$W/initramfs.cpio.zst"
stamp "initramfs $(( $(stat -c %s "$W/initramfs.cpio.zst") / 1048576 )) MB"

############ boot ############
if [ "$ACCEL" = auto ]; then
  ACCEL=tcg
  # a /dev/kvm can exist and still not boot a stock kernel: require a console line within 10 s
  if [ -w /dev/kvm ] && timeout 10 qemu-system-x86_64 -machine q35,accel=kvm -cpu host -m 256 \
       -kernel "$W/kernel/boot/vmlinuz-$KV" -append "console=ttyS0 panic=-1 rdinit=/nonexistent" \
       -display none -monitor none -serial stdio -no-reboot 2>&1 | grep -q -m1 'Linux version'; then ACCEL=kvm; fi
fi
case $ACCEL in
  kvm) QACCEL="-machine q35,accel=kvm -cpu host" ;;
  *)   QACCEL="-machine q35 -accel tcg,thread=multi -cpu max" ;;
esac
stamp "booting (accel=$ACCEL)"
set +e
timeout "$GUEST_TIMEOUT" qemu-system-x86_64 $QACCEL -smp 2 -m 3072 \
  -kernel "$W/kernel/boot/vmlinuz-$KV" -initrd "$W/initramfs.cpio.zst" \
  -append "console=ttyS0 panic=-1 loglevel=4" \
  -display none -monitor none -serial stdio -no-reboot > out/console.log 2>&1
qrc=$?
set -e
grep -a -E 'HWCAP|HWST-A-BEGIN|HWST-A-END|HW-RESULT|^  |gpio-sim|BUG|Oops' out/console.log || true
stamp "qemu rc=$qrc"
grep -aq 'HWCAP-BOOT' out/console.log || skip "the VM did not boot (qemu rc=$qrc; see $W/out/console.log)"
grep -a '^HW-RESULT ' out/console.log | sed 's/^HW-RESULT //; s/\r$//' > "$RESULTS.tmp"
grep -aq 'HWCAP-DONE' out/console.log || echo "FAIL hw.guest_complete: the guest did not finish (qemu rc=$qrc)" >> "$RESULTS.tmp"
if [ -n "$ST_ON" ]; then
  if [ -n "$ST_FAIL" ]; then
    echo "FAIL hw.stationd_capture: $ST_FAIL" >> "$RESULTS.tmp"
  elif ! grep -q '^FAIL hw.stationd_capture' "$RESULTS.tmp"; then
    { grep -a '^HWST-A ' out/console.log || true; } | sed 's/^HWST-A //; s/\r$//' > "$ST/guest-A"
    end=$({ grep -a '^HWST-A-END ' out/console.log || true; } | tr -d '\r' | head -n 1)
    if [ -z "$end" ]; then
      echo "FAIL hw.stationd_capture: the guest sent no A (did it reach the case? see $W/out/console.log)" >> "$RESULTS.tmp"
    elif [ "$end" != "HWST-A-END $(wc -l < "$ST/guest-A") $(md5sum < "$ST/guest-A" | cut -d' ' -f1)" ]; then
      echo "FAIL hw.stationd_capture: A garbled on the console (guest: ${end#HWST-A-END }, received $(wc -l < "$ST/guest-A") lines)" >> "$RESULTS.tmp"
    else
      # same points in the same order, each coordinate within 1e-6 mm
      awk -v tol=1e-6 'NR == FNR { ref[FNR] = $0; nref = FNR; next }
        { n = FNR; split(ref[FNR], r); if (NF != 3) bad = bad ? bad : "line " FNR " of the guest A: " $0
          for (i = 1; i <= 3; i++) { d = $i - r[i]; d = d < 0 ? -d : d; if (d > dmax) dmax = d } }
        END { if (!bad && n != nref) bad = sprintf("%d points in the guest, %d in the replay", n, nref)
              if (!bad && dmax > tol) bad = sprintf("coordinates differ by up to %.3g mm", dmax)
              if (bad) print "FAIL hw.stationd_capture: " bad
              else printf "PASS hw.stationd_capture: %d points equal to the replay (max |d| %.3g mm)\n", n, dmax }' \
        "$ST/ref-A" "$ST/guest-A" >> "$RESULTS.tmp"
    fi
  fi
  grep 'hw.stationd_capture' "$RESULTS.tmp" || true
fi
mv "$RESULTS.tmp" "$RESULTS"
exit 0
