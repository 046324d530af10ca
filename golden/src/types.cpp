// Explicit instantiations of the core types for the two scalar types the project uses.
#include "rtgs/golden/types.hpp"

namespace rtgs::golden {
template struct Image<float>;
template struct Image<double>;
template struct Camera<float>;
template struct Camera<double>;
template struct GaussianMap<float>;
template struct GaussianMap<double>;
}  // namespace rtgs::golden
