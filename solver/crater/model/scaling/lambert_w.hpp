// The principal branch of the Lambert function, which Katsuragi & Durian's penetration depth
// needs (the paper's Eq. eq_katsuragi).
#pragma once

namespace crater::scaling {

// W₀(x): the solution w ≥ −1 of w e^w = x, for x ≥ −1/e. Throws std::domain_error below −1/e.
double lambert_w0(double x);

}  // namespace crater::scaling
