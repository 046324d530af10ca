/* Client library of `rtgs-vp serve`: the driver's port layer (rtgs_port) over a Unix socket, so
 * the unchanged C99 driver and an application run in their own process (under gdb, valgrind,
 * ...) against the virtual platform. Also starts the SM firmware's frame program for a frame.
 * C99 + POSIX; one client object per connection, not thread-safe. Wire protocol: rtgs_wire.h. */
#ifndef RTGS_CLIENT_H
#define RTGS_CLIENT_H

#include <stddef.h>

#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/driver/rtgs_wire.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rtgs_client rtgs_client;

/* Connect to the server at socket_path and say hello (name: for the server's log). NULL on
 * failure, with the reason in err (err_len bytes, may be 0). */
rtgs_client* rtgs_client_connect(const char* socket_path, const char* name, char* err, size_t err_len);
/* The port to give rtgs_init (valid until rtgs_client_close). Its calls return -1 (a bus error)
 * for an access the server refused or once the connection is gone. */
const rtgs_port* rtgs_client_port(rtgs_client* c);
/* Start the SM firmware's frame program (rtgs_wire.h) for the next RTGS_execute. 0 or -1. */
int rtgs_client_sm_run_frame(rtgs_client* c, const rtgs_sm_frame* f);
/* Wait until the SMs are idle: 0 they finished cleanly, 1 they reported an error (its text in
 * err), -1 the connection failed. */
int rtgs_client_sm_join(rtgs_client* c, char* err, size_t err_len);
/* Why the last call failed (connection lost, refused access, the server's error message). */
const char* rtgs_client_error(const rtgs_client* c);
/* Say goodbye and close (NULL is fine). */
void rtgs_client_close(rtgs_client* c);

#ifdef __cplusplus
}
#endif
#endif /* RTGS_CLIENT_H */
