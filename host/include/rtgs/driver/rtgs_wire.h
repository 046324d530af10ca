/* The wire protocol between `rtgs-vp serve` and its client (rtgs_client.h), version 1.
 * One client at a time over a Unix stream socket; every message is a 16-byte header and a
 * payload; the client sends a request and waits for its reply (TRACE has none). Memory travels
 * in the messages (no shared mapping): every client access is a timed transaction of the host
 * CPU model, as in-process. Little-endian. docs/serve.md is the prose. */
#ifndef RTGS_WIRE_H
#define RTGS_WIRE_H

#include <stdint.h>

#define RTGS_WIRE_MAGIC 0x57475452u /* "RTGW" */
#define RTGS_WIRE_VERSION 1u
#define RTGS_WIRE_MAX_PAYLOAD (64u << 20) /* larger messages are refused */

typedef struct rtgs_wire_header {
  uint32_t magic;   /* RTGS_WIRE_MAGIC */
  uint16_t version; /* RTGS_WIRE_VERSION */
  uint16_t type;    /* RTGS_WIRE_* (a reply: the request's type | RTGS_WIRE_REPLY) */
  uint32_t length;  /* payload bytes after the header */
  uint32_t tag;     /* the client's request number; the reply carries it back */
} rtgs_wire_header;

/* Requests (client -> server) and their payloads. */
enum {
  RTGS_WIRE_HELLO = 1,        /* rtgs_wire_hello; must be first */
  RTGS_WIRE_REG_READ = 2,     /* u32 offset in REGS -> reply value */
  RTGS_WIRE_REG_WRITE = 3,    /* u32 offset, u32 value */
  RTGS_WIRE_MEM_READ = 4,     /* u64 addr, u64 len -> reply data */
  RTGS_WIRE_MEM_WRITE = 5,    /* u64 addr, then the data */
  RTGS_WIRE_WAIT_NS = 6,      /* u64 ns: simulated time passes */
  RTGS_WIRE_NOW_NS = 7,       /* (none) */
  RTGS_WIRE_WAIT_IRQ = 8,     /* u64 timeout_ns -> reply value 1: line high, 0: timeout */
  RTGS_WIRE_TRACE = 9,        /* u32 begin, then the call's name (no reply) */
  RTGS_WIRE_SM_RUN_FRAME = 10, /* rtgs_sm_frame: start the SM firmware's frame program */
  RTGS_WIRE_SM_JOIN = 11,     /* (none): wait until the SMs are idle -> reply text: their error */
  RTGS_WIRE_BYE = 12,         /* (none): the client is done */
  RTGS_WIRE_REPLY = 0x80,
  RTGS_WIRE_ERROR = 0xFF      /* server -> client: text; the server closes the connection */
};

typedef struct rtgs_wire_hello {
  uint32_t pid;      /* the client's process id (for the log) */
  uint32_t reserved;
  char name[48];     /* the client's name (for the log), NUL-terminated */
} rtgs_wire_hello;

/* Every reply's payload starts with this; MEM_READ's data and SM_JOIN's text follow it. */
typedef struct rtgs_wire_reply {
  int32_t status;  /* 0 ok; -1 bus error (outside the device, or an error response) */
  uint32_t value;  /* REG_READ: the value; WAIT_IRQ: 1 / 0; HELLO: the server's protocol version */
  uint64_t now_ns; /* the host CPU model's time after the request */
} rtgs_wire_reply;

/* SM_RUN_FRAME: one frame of the built-in SM firmware (per iteration: project and sort the
 * store for the camera into the block, write Input_done, wait gradient_ready; tracking frames
 * also prune nothing and write pruning_done), as `firmware::sm_run_frame` runs it in-process. */
typedef struct rtgs_sm_frame {
  uint32_t seq;         /* rtgs_next_seq() before RTGS_execute */
  uint32_t frame_id;
  uint32_t keyframe;    /* no pruning handshake */
  uint32_t render_only; /* one iteration, no pruning handshake */
  uint64_t store_addr;  /* the Gaussian store (rtgs_store_header) */
  uint64_t block_addr;  /* where the sorted-Gaussian block goes */
  uint64_t block_bytes; /* its capacity: a larger block fails the frame */
  uint64_t pose_addr;   /* non-zero: each iteration projects with the pose block's T_cw */
  uint32_t width, height;
  float fx, fy, cx, cy;
  float T_cw[16];       /* row-major world-to-camera pose (when pose_addr is 0) */
  float dilation;       /* low-pass dilation of the projection (0: the default 0.3) */
  uint32_t reserved;
  /* Pruning (firmware plug-ins in `run`; 0 elsewhere): the render mask, one byte per Gaussian
   * (1 rendered, 0 pruned), which the SM side keeps; the PEs' pruning scores (one float per
   * Gaussian, written before each gradient_ready); how many Gaussians. */
  uint64_t mask_addr;
  uint64_t score_addr;
  uint32_t gaussians;
  uint32_t reserved2;
} rtgs_sm_frame;

#endif /* RTGS_WIRE_H */
