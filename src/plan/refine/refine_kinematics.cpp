#include "refine_kinematics.h"

#include <cassert>
#include <cmath>

namespace roadmap::refine {
namespace {

// A(s) = sin(phi)/phi, B(s) = (1 - cos phi)/phi^2 with s = phi^2, and their s-derivatives.
struct Coefficients {
  double A, B, dA, dB;
};
Coefficients coefficients(double s) {
  if (s < 1e-2) {  // series: truncation error below 1e-12
    return {1.0 - s * (1.0 / 6 - s * (1.0 / 120 - s / 5040)), 0.5 - s * (1.0 / 24 - s * (1.0 / 720 - s / 40320)),
            -1.0 / 6 + s * (1.0 / 60 - s / 1680), -1.0 / 24 + s * (1.0 / 360 - s / 13440)};
  }
  // One sincos of phi / 2: sin phi = 2 sh ch, cos phi = 1 - 2 sh^2, and 1 - cos phi without cancellation.
  const double phi = std::sqrt(s);
  double sh, ch;
  sincos(0.5 * phi, &sh, &ch);
  const double sn = 2.0 * sh * ch, vers = 2.0 * sh * sh, cs = 1.0 - vers;
  return {sn / phi, vers / s, (phi * cs - sn) / (2.0 * s * phi), (phi * sn - 2.0 * vers) / (2.0 * s * s)};
}

// One section's transform at xi = 1 with its joint, and the derivatives w.r.t. u and v.
struct SectionJet {
  Eigen::Matrix3d R, dR[2];
  Eigen::Vector3d p, dp[2];
};

SectionJet sectionJet(double u, double v, const SectionGeometry& section, bool derivatives) {
  const Coefficients c = coefficients(u * u + v * v);
  // Rotation by phi about (-sin theta, cos theta, 0): R = I + A K + B K^2 (Rodrigues), K = skew(-v, u, 0).
  Eigen::Matrix3d K, K2, dK[2], dK2[2];
  K << 0, 0, u, 0, 0, v, -u, -v, 0;
  K2 << -u * u, -u * v, 0, -u * v, -v * v, 0, 0, 0, -(u * u + v * v);
  dK[0] << 0, 0, 1, 0, 0, 0, -1, 0, 0;
  dK[1] << 0, 0, 0, 0, 0, 1, 0, -1, 0;
  dK2[0] << -2 * u, -v, 0, -v, 0, 0, 0, 0, -2 * u;
  dK2[1] << 0, -u, 0, -u, -2 * v, 0, 0, 0, -2 * v;
  const double w[2] = {u, v};
  const double L = section.L;
  SectionJet j;
  j.R = Eigen::Matrix3d::Identity() + c.A * K + c.B * K2;
  j.p = L * Eigen::Vector3d(c.B * u, c.B * v, c.A);
  for (int k = 0; k < 2 && derivatives; ++k) {
    const double dA = 2 * w[k] * c.dA, dB = 2 * w[k] * c.dB;
    j.dR[k] = dA * K + c.A * dK[k] + dB * K2 + c.B * dK2[k];
    j.dp[k] = L * Eigen::Vector3d(dB * u + (k == 0 ? c.B : 0.0), dB * v + (k == 1 ? c.B : 0.0), dA);
  }
  if (section.sigma != 0.0) {
    j.p += section.sigma * j.R.col(2);
    for (int k = 0; k < 2 && derivatives; ++k) j.dp[k] += section.sigma * j.dR[k].col(2);
  }
  if (section.gamma != 0.0) {
    double cg = std::cos(section.gamma), sg = std::sin(section.gamma);
    Eigen::Matrix3d rz;
    rz << cg, -sg, 0, sg, cg, 0, 0, 0, 1;
    j.R = (j.R * rz).eval();
    for (int k = 0; k < 2 && derivatives; ++k) j.dR[k] = (j.dR[k] * rz).eval();
  }
  return j;
}

template <int D>
void sectionJets(const Bending<D>& w, const RobotDescription& robot, bool derivatives, SectionJet* s) {
  assert(robot.sectionCount() == D / 2);
  for (int i = 0; i < D / 2; ++i) s[i] = sectionJet(w[2 * i], w[2 * i + 1], robot.sections[i], derivatives);
}

// base[i]: the orientation of section i's base frame in the world frame, R_0 ... R_{i-1} (i >= 1).
template <int D>
void baseRotations(const SectionJet* s, Eigen::Matrix3d* base) {
  if constexpr (D > 2) base[1] = s[0].R;
  for (int i = 2; i < D / 2; ++i) base[i] = base[i - 1] * s[i - 1].R;
}

}  // namespace

template <int D>
Bending<D> bendingOfLengths(const ArmLengths& l, const RobotDescription& robot) {
  Bending<D> w;
  for (int i = 0; i < D / 2; ++i) {
    const double r = robot.sections[i].r;
    w[2 * i] = (2.0 * l[i][0] - l[i][1]) / (std::sqrt(3.0) * r);
    w[2 * i + 1] = l[i][1] / r;
  }
  return w;
}

template <int D>
ArmLengths lengthsOfBending(const Bending<D>& w, const RobotDescription& robot) {
  ArmLengths l(D / 2);
  for (int i = 0; i < D / 2; ++i) {
    const double r = robot.sections[i].r, l2 = r * w[2 * i + 1];
    l[i] = {0.5 * (std::sqrt(3.0) * r * w[2 * i] + l2), l2};
  }
  return l;
}

// tip = R_0 (R_1 (... p_{n-1}) + p_1) + p_0, evaluated from the last section back.
template <int D>
Eigen::Vector3d tipOf(const Bending<D>& w, const RobotDescription& robot) {
  constexpr int n = D / 2;
  SectionJet s[n];
  sectionJets<D>(w, robot, false, s);
  Eigen::Vector3d tail = s[n - 1].p;
  for (int i = n - 2; i >= 0; --i) tail = s[i].R * tail + s[i].p;
  return tail;
}

// Column of section i: base_i (dR_i tail_{i+1} + dp_i), tail_{i+1} the tip in section i+1's base frame.
template <int D>
TipJet<D> tipJet(const Bending<D>& w, const RobotDescription& robot) {
  constexpr int n = D / 2;
  SectionJet s[n];
  sectionJets<D>(w, robot, true, s);
  Eigen::Vector3d tail[n];
  tail[n - 1] = s[n - 1].p;
  for (int i = n - 2; i >= 0; --i) tail[i] = s[i].R * tail[i + 1] + s[i].p;
  Eigen::Matrix3d base[n];
  baseRotations<D>(s, base);
  TipJet<D> t;
  t.tip = tail[0];
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d local = i + 1 < n ? Eigen::Vector3d(s[i].dR[k] * tail[i + 1] + s[i].dp[k]) : s[i].dp[k];
      t.J.col(2 * i + k) = i == 0 ? local : Eigen::Vector3d(base[i] * local);
    }
  return t;
}

// The tangent is R_0 ... R_{n-1} e_z; column of section i: base_i dR_i z_{i+1}, z_{i+1} the tangent in section
// i+1's base frame (Rz(gamma) on the right of the last R leaves its z axis).
template <int D>
TangentJet<D> tangentJet(const Bending<D>& w, const RobotDescription& robot) {
  constexpr int n = D / 2;
  SectionJet s[n];
  sectionJets<D>(w, robot, true, s);
  Eigen::Vector3d z[n];
  z[n - 1] = s[n - 1].R.col(2);
  for (int i = n - 2; i >= 0; --i) z[i] = s[i].R * z[i + 1];
  Eigen::Matrix3d base[n];
  baseRotations<D>(s, base);
  TangentJet<D> t;
  t.tangent = z[0];
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d local = i + 1 < n ? Eigen::Vector3d(s[i].dR[k] * z[i + 1]) : s[i].dR[k].col(2);
      t.J.col(2 * i + k) = i == 0 ? local : Eigen::Vector3d(base[i] * local);
    }
  return t;
}

#define ROADMAP_REFINE_KINEMATICS(D)                                                   \
  template Bending<D> bendingOfLengths<D>(const ArmLengths&, const RobotDescription&); \
  template ArmLengths lengthsOfBending<D>(const Bending<D>&, const RobotDescription&); \
  template Eigen::Vector3d tipOf<D>(const Bending<D>&, const RobotDescription&);       \
  template TipJet<D> tipJet<D>(const Bending<D>&, const RobotDescription&);            \
  template TangentJet<D> tangentJet<D>(const Bending<D>&, const RobotDescription&);
ROADMAP_REFINE_KINEMATICS(2)
ROADMAP_REFINE_KINEMATICS(4)
ROADMAP_REFINE_KINEMATICS(6)
ROADMAP_REFINE_KINEMATICS(8)
ROADMAP_REFINE_KINEMATICS(10)
#undef ROADMAP_REFINE_KINEMATICS

}  // namespace roadmap::refine
