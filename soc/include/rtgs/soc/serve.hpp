// `rtgs-vp serve`: the SoC waits on a Unix socket for a client (rtgs_client.h) and carries out
// its driver's register and memory accesses, waits and SM frame programs as the host CPU model
// (wire protocol: rtgs_wire.h, docs/serve.md). One client at a time; a client that goes away,
// even mid-frame, is reported and the next one is served.
#pragma once

#include <string>

#include "rtgs/common/config.hpp"

namespace rtgs::soc {

struct ServeOptions {
  std::string socket;        ///< the socket's path (created; a stale socket there is replaced)
  unsigned clients = 0;      ///< serve this many clients, then exit (0: until SIGINT / SIGTERM)
  std::string out;           ///< folder for serve.json (the clients and the device's findings); "" none
  std::string vcd, trace;    ///< waveform of the whole session
  double message_timeout_s = 10;  ///< a started message must be complete within this (host) time
  std::string firmware;      ///< a firmware plug-in for the SM frame programs ("" the built-in)
};

/// Exit code: 0, 2 (bad argument: the socket cannot be created), 3 (runtime failure).
int run_serve(const Config& cfg, const ServeOptions& o);

}  // namespace rtgs::soc
