#include "rtgs/modules/preprocessing_engine.hpp"

namespace rtgs::modules {

PreprocessingEngine::PreprocessingEngine(sc_core::sc_module_name name, int index)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, 100 + index), sig_busy("busy"),
      sig_batches("batches"), index_(index) {}

}  // namespace rtgs::modules
