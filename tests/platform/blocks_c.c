/* The shared-memory block layouts as a C99 compiler lays out rtgs_blocks.h's structs: a table
 * test_blocks.cpp compares with the firmware's C++ structs (offsets measured, not copied). */
#include <stddef.h>

#include "rtgs/rtgs_blocks.h"
#include "blocks_c.h"

#define ROW(T, f) {#T, #f, offsetof(T, f), sizeof(((T*)0)->f)},
#define FLAG(f, off, bytes) ROW(rtgs_flag, f)
#define POSE(f, off, bytes) ROW(rtgs_pose_block, f)
#define OBS(f, off, bytes) ROW(rtgs_observation_header, f)
#define STORE(f, off, bytes) ROW(rtgs_store_header, f)
#define PROJ(f, off, bytes) ROW(rtgs_projected_header, f)
#define REC(f, off, bytes) ROW(rtgs_projected_record, f)
#define STATS(f, off, bytes) ROW(rtgs_stats_header, f)
#define ITER(f, off, bytes) ROW(rtgs_iteration_stats, f)
#define OPT(f, off, bytes) ROW(rtgs_optimizer_header, f)

const struct c_field c_fields[] = {
    RTGS_FLAG_FIELDS(FLAG) RTGS_POSE_BLOCK_FIELDS(POSE) RTGS_OBSERVATION_HEADER_FIELDS(OBS)
    RTGS_STORE_HEADER_FIELDS(STORE) RTGS_PROJECTED_HEADER_FIELDS(PROJ) RTGS_PROJECTED_RECORD_FIELDS(REC)
    RTGS_STATS_HEADER_FIELDS(STATS) RTGS_ITERATION_STATS_FIELDS(ITER) RTGS_OPTIMIZER_HEADER_FIELDS(OPT)
    {NULL, NULL, 0, 0}};

const struct c_field c_sizes[] = {
    {"rtgs_flag", "", sizeof(rtgs_flag), 0},
    {"rtgs_pose_block", "", sizeof(rtgs_pose_block), 0},
    {"rtgs_observation_header", "", sizeof(rtgs_observation_header), 0},
    {"rtgs_store_header", "", sizeof(rtgs_store_header), 0},
    {"rtgs_projected_header", "", sizeof(rtgs_projected_header), 0},
    {"rtgs_projected_record", "", sizeof(rtgs_projected_record), 0},
    {"rtgs_stats_header", "", sizeof(rtgs_stats_header), 0},
    {"rtgs_iteration_stats", "", sizeof(rtgs_iteration_stats), 0},
    {"rtgs_optimizer_header", "", sizeof(rtgs_optimizer_header), 0},
    {NULL, NULL, 0, 0}};

long c_standard(void) { return __STDC_VERSION__; }
