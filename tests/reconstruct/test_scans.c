/* placeholder replaced below */
int test_scan_main(int argc, char **argv);
int test_scan_main(int argc, char **argv) { (void)argc; (void)argv; return 77; }
