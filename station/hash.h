/* SHA-256 of files and buffers (FIPS 180-4), for visit.json: which
 * calibration a visit was made with. */
#ifndef STATION_HASH_H
#define STATION_HASH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct st_sha256 {
	uint32_t h[8];
	uint64_t n_bytes;
	unsigned char buf[64];
	size_t n_buf;
} st_sha256;

void st_sha256_init(st_sha256 *c);
void st_sha256_update(st_sha256 *c, const void *data, size_t len);
/* Writes 64 hex digits and a NUL into hex. */
void st_sha256_final(st_sha256 *c, char hex[65]);
/* The hash of a whole file; 0 or a negative errno. */
int st_sha256_file(const char *path, char hex[65]);

#ifdef __cplusplus
}
#endif

#endif /* STATION_HASH_H */
