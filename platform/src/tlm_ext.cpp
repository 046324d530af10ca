#include "rtgs/platform/tlm_ext.hpp"

#include <fmt/format.h>

namespace rtgs::platform {

const char* initiator_name(int id) {
  switch (id) {
    case kInitHost: return "host";
    case kInitSm: return "sm";
    case kInitRtgs: return "rtgs";
    default: return "unknown";
  }
}

BusError::BusError(const std::string& who, const tlm::tlm_generic_payload& tx)
    : std::runtime_error(fmt::format("{}: {} of {} bytes at 0x{:x} failed: {}", who,
                                     tx.is_read() ? "read" : (tx.is_write() ? "write" : "command"),
                                     tx.get_data_length(), tx.get_address(), tx.get_response_string())),
      address(tx.get_address()),
      status(tx.get_response_status()) {}

}  // namespace rtgs::platform
