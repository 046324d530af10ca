/* rtgs_client: the driver's port over the `rtgs-vp serve` socket (rtgs_client.h, rtgs_wire.h). */
#define _POSIX_C_SOURCE 200809L
#include "rtgs/driver/rtgs_client.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

/* A reply usually comes within microseconds: spin (non-blocking reads) this long before
 * sleeping in recv, so that a round trip does not pay two scheduler wake-ups. */
#define RTGS_CLIENT_SPIN_NS 50000

struct rtgs_client {
  int fd;
  int broken; /* the connection failed: every call fails fast */
  uint32_t tag;
  uint64_t now_ns;
  rtgs_port port;
  char error[256];
  uint8_t* buf; /* reply payloads */
  size_t cap;
};

static void set_error(rtgs_client* c, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->error, sizeof c->error, fmt, ap);
  va_end(ap);
}

static int send_iov(int fd, struct iovec* iov, int n) {
  while (n > 0) {
    struct msghdr m;
    ssize_t k;
    memset(&m, 0, sizeof m);
    m.msg_iov = iov;
    m.msg_iovlen = (size_t)n;
    k = sendmsg(fd, &m, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return -1;
    while (n > 0 && (size_t)k >= iov->iov_len) {
      k -= (ssize_t)iov->iov_len;
      ++iov;
      --n;
    }
    if (n > 0) {
      iov->iov_base = (uint8_t*)iov->iov_base + k;
      iov->iov_len -= (size_t)k;
    }
  }
  return 0;
}
static uint64_t mono_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (uint64_t)t.tv_sec * 1000000000ull + (uint64_t)t.tv_nsec;
}
static int recv_all(int fd, void* p, size_t n) {
  uint8_t* b = (uint8_t*)p;
  uint64_t spin_until = 0;
  while (n) {
    ssize_t k = recv(fd, b, n, MSG_DONTWAIT);
    if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (!spin_until) spin_until = mono_ns() + RTGS_CLIENT_SPIN_NS;
      if (mono_ns() < spin_until) continue;
      k = recv(fd, b, n, 0);
    }
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return -1;
    b += k;
    n -= (size_t)k;
  }
  return 0;
}

/* One request (head + optional tail) and, unless TRACE, its reply; the reply's payload after
 * rtgs_wire_reply is in c->buf (*extra bytes). Returns the reply's status, or -1. */
static int call(rtgs_client* c, uint16_t type, const void* head, size_t head_len, const void* tail, size_t tail_len,
                rtgs_wire_reply* rep, size_t* extra) {
  rtgs_wire_header h;
  rtgs_wire_header r;
  if (c->broken) return -1;
  if (head_len + tail_len > RTGS_WIRE_MAX_PAYLOAD) {
    set_error(c, "request of %zu bytes exceeds the protocol's limit of %u", head_len + tail_len, RTGS_WIRE_MAX_PAYLOAD);
    return -1;
  }
  h.magic = RTGS_WIRE_MAGIC;
  h.version = RTGS_WIRE_VERSION;
  h.type = type;
  h.length = (uint32_t)(head_len + tail_len);
  h.tag = ++c->tag;
  {
    struct iovec iov[3];
    int n = 0;
    iov[n].iov_base = &h;
    iov[n++].iov_len = sizeof h;
    if (head_len) {
      iov[n].iov_base = (void*)head;
      iov[n++].iov_len = head_len;
    }
    if (tail_len) {
      iov[n].iov_base = (void*)tail;
      iov[n++].iov_len = tail_len;
    }
    if (send_iov(c->fd, iov, n)) {
      set_error(c, "connection to the server lost while sending (%s)", strerror(errno));
      c->broken = 1;
      return -1;
    }
  }
  if (type == RTGS_WIRE_TRACE) return 0;
  if (recv_all(c->fd, &r, sizeof r)) {
    set_error(c, "connection to the server lost while waiting for a reply");
    c->broken = 1;
    return -1;
  }
  if (r.magic != RTGS_WIRE_MAGIC || r.length > RTGS_WIRE_MAX_PAYLOAD) {
    set_error(c, "malformed reply from the server");
    c->broken = 1;
    return -1;
  }
  if (r.length > c->cap) {
    uint8_t* nb = (uint8_t*)realloc(c->buf, r.length + 1);
    if (!nb) { set_error(c, "out of memory"); c->broken = 1; return -1; }
    c->buf = nb;
    c->cap = r.length;
  }
  if (recv_all(c->fd, c->buf, r.length)) {
    set_error(c, "connection to the server lost inside a reply");
    c->broken = 1;
    return -1;
  }
  c->buf[r.length] = 0;
  if (r.type == RTGS_WIRE_ERROR) {
    set_error(c, "server: %s", (const char*)c->buf);
    c->broken = 1;
    return -1;
  }
  if (r.type != (type | RTGS_WIRE_REPLY) || r.tag != h.tag || r.length < sizeof *rep) {
    set_error(c, "reply out of order (type %u tag %u for request %u tag %u)", r.type, r.tag, type, h.tag);
    c->broken = 1;
    return -1;
  }
  memcpy(rep, c->buf, sizeof *rep);
  c->now_ns = rep->now_ns;
  if (extra) *extra = r.length - sizeof *rep;
  if (rep->status != 0) {
    if (r.length > sizeof *rep)
      set_error(c, "the server refused the request: %s", (const char*)c->buf + sizeof *rep);
    else
      set_error(c, "the access got an error response (status %d)", rep->status);
  }
  return rep->status;
}

static int p_reg_read(void* ctx, uint32_t off, uint32_t* v) {
  rtgs_wire_reply rep;
  int rc = call((rtgs_client*)ctx, RTGS_WIRE_REG_READ, &off, 4, NULL, 0, &rep, NULL);
  if (rc == 0) *v = rep.value;
  return rc;
}
static int p_reg_write(void* ctx, uint32_t off, uint32_t v) {
  uint32_t p[2];
  rtgs_wire_reply rep;
  p[0] = off;
  p[1] = v;
  return call((rtgs_client*)ctx, RTGS_WIRE_REG_WRITE, p, 8, NULL, 0, &rep, NULL);
}
static int p_mem_read(void* ctx, uint64_t addr, void* dst, size_t len) {
  rtgs_client* c = (rtgs_client*)ctx;
  uint64_t p[2];
  rtgs_wire_reply rep;
  size_t extra = 0;
  int rc;
  p[0] = addr;
  p[1] = len;
  rc = call(c, RTGS_WIRE_MEM_READ, p, 16, NULL, 0, &rep, &extra);
  if (rc != 0) return rc;
  if (extra != len) {
    set_error(c, "memory read of %zu bytes answered with %zu", len, extra);
    c->broken = 1;
    return -1;
  }
  memcpy(dst, c->buf + sizeof rep, len);
  return 0;
}
static int p_mem_write(void* ctx, uint64_t addr, const void* src, size_t len) {
  rtgs_wire_reply rep;
  return call((rtgs_client*)ctx, RTGS_WIRE_MEM_WRITE, &addr, 8, src, len, &rep, NULL);
}
static void p_wait_ns(void* ctx, uint64_t ns) {
  rtgs_wire_reply rep;
  call((rtgs_client*)ctx, RTGS_WIRE_WAIT_NS, &ns, 8, NULL, 0, &rep, NULL);
}
static uint64_t p_now_ns(void* ctx) {
  rtgs_client* c = (rtgs_client*)ctx;
  rtgs_wire_reply rep;
  if (call(c, RTGS_WIRE_NOW_NS, NULL, 0, NULL, 0, &rep, NULL) != 0) return c->now_ns;
  return rep.now_ns;
}
static int p_wait_irq(void* ctx, uint64_t timeout_ns) {
  rtgs_wire_reply rep;
  if (call((rtgs_client*)ctx, RTGS_WIRE_WAIT_IRQ, &timeout_ns, 8, NULL, 0, &rep, NULL) != 0) return 0;
  return rep.value ? 1 : 0;
}
static void p_trace(void* ctx, const char* what, int begin) {
  uint32_t b = begin ? 1u : 0u;
  call((rtgs_client*)ctx, RTGS_WIRE_TRACE, &b, 4, what, strlen(what), NULL, NULL);
}

rtgs_client* rtgs_client_connect(const char* socket_path, const char* name, char* err, size_t err_len) {
  struct sockaddr_un a;
  rtgs_client* c;
  rtgs_wire_hello hello;
  rtgs_wire_reply rep;
  if (!socket_path || strlen(socket_path) >= sizeof a.sun_path) {
    if (err_len) snprintf(err, err_len, "socket path missing or longer than %zu bytes", sizeof a.sun_path - 1);
    return NULL;
  }
  c = (rtgs_client*)calloc(1, sizeof *c);
  if (!c) {
    if (err_len) snprintf(err, err_len, "out of memory");
    return NULL;
  }
  c->fd = socket(AF_UNIX, SOCK_STREAM, 0);
  memset(&a, 0, sizeof a);
  a.sun_family = AF_UNIX;
  strcpy(a.sun_path, socket_path);
  if (c->fd < 0 || connect(c->fd, (struct sockaddr*)&a, sizeof a) != 0) {
    if (err_len) snprintf(err, err_len, "cannot connect to %s: %s (is `rtgs-vp serve --socket %s` running?)", socket_path,
                          strerror(errno), socket_path);
    if (c->fd >= 0) close(c->fd);
    free(c);
    return NULL;
  }
  memset(&hello, 0, sizeof hello);
  hello.pid = (uint32_t)getpid();
  snprintf(hello.name, sizeof hello.name, "%s", name ? name : "client");
  if (call(c, RTGS_WIRE_HELLO, &hello, sizeof hello, NULL, 0, &rep, NULL) != 0) {
    if (err_len) snprintf(err, err_len, "%s", c->error);
    close(c->fd);
    free(c->buf);
    free(c);
    return NULL;
  }
  c->port.ctx = c;
  c->port.reg_read = p_reg_read;
  c->port.reg_write = p_reg_write;
  c->port.mem_read = p_mem_read;
  c->port.mem_write = p_mem_write;
  c->port.wait_ns = p_wait_ns;
  c->port.now_ns = p_now_ns;
  c->port.wait_irq = p_wait_irq;
  c->port.trace = p_trace;
  return c;
}

const rtgs_port* rtgs_client_port(rtgs_client* c) { return &c->port; }

int rtgs_client_sm_run_frame(rtgs_client* c, const rtgs_sm_frame* f) {
  rtgs_wire_reply rep;
  return call(c, RTGS_WIRE_SM_RUN_FRAME, f, sizeof *f, NULL, 0, &rep, NULL) == 0 ? 0 : -1;
}

int rtgs_client_sm_join(rtgs_client* c, char* err, size_t err_len) {
  rtgs_wire_reply rep;
  size_t extra = 0;
  if (call(c, RTGS_WIRE_SM_JOIN, NULL, 0, NULL, 0, &rep, &extra) != 0) return -1;
  if (err_len) snprintf(err, err_len, "%.*s", (int)extra, (const char*)c->buf + sizeof rep);
  return extra ? 1 : 0;
}

const char* rtgs_client_error(const rtgs_client* c) { return c ? c->error : "no client"; }

void rtgs_client_close(rtgs_client* c) {
  rtgs_wire_reply rep;
  if (!c) return;
  if (!c->broken) call(c, RTGS_WIRE_BYE, NULL, 0, NULL, 0, &rep, NULL);
  close(c->fd);
  free(c->buf);
  free(c);
}
