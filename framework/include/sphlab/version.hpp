#pragma once
namespace sphlab {
/// Framework version; plugin libraries built against another version are refused.
inline constexpr const char* kVersion = "0.2.0";
}  // namespace sphlab
