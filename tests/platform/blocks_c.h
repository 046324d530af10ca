/* Offsets and sizes of rtgs_blocks.h's structs as the C compiler lays them out (blocks_c.c). */
#ifndef RTGS_TEST_BLOCKS_C_H
#define RTGS_TEST_BLOCKS_C_H
#include <stddef.h>
#ifdef __cplusplus
extern "C" {
#endif
struct c_field {
  const char* block;
  const char* field;
  size_t offset, bytes;
};
extern const struct c_field c_fields[]; /* ends with a NULL block */
extern const struct c_field c_sizes[];  /* offset: sizeof(block) */
long c_standard(void);
#ifdef __cplusplus
}
#endif
#endif
