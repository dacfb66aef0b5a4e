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
/// Mass of a sphere of radius r [m] and density rho [kg/m^3]: m = rho (4/3) pi r^3 [kg].
inline double sphere_mass(double r, double density) { return density * 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace pipeflow
