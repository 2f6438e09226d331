// H5MD unit strings (units module 1.0: factors separated by spaces, signed powers), shared by
// the result file's writers and the summary list.
#pragma once

namespace crater::units {

inline constexpr const char* kMetre = "m";
inline constexpr const char* kSecond = "s";
inline constexpr const char* kPerSecond = "s-1";
inline constexpr const char* kSpeed = "m s-1";
inline constexpr const char* kAcceleration = "m s-2";
inline constexpr const char* kSpeedSquared = "m+2 s-2";
inline constexpr const char* kRadian = "rad";
inline constexpr const char* kAngularSpeed = "rad s-1";
inline constexpr const char* kNewton = "N";
inline constexpr const char* kKilogram = "kg";
inline constexpr const char* kPascal = "Pa";

}  // namespace crater::units
