#include "kernels/detail/fill.hpp"

namespace csro::kernels::detail {
void fill_math_ref(KernelTable&) {}
}  // namespace csro::kernels::detail
