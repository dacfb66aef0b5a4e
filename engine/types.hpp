// Basic types and constants shared by the whole engine. SI units everywhere.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace pipeflow {

using Vec3 = Eigen::Vector3d;

/// Standard gravity [m/s^2]; the engine's gravity acts along -z.
inline constexpr double kGravity = 9.81;
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace pipeflow
