#include "refine_kinematics.h"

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

SectionJet sectionJet(double u, double v, const RobotDescription& robot, bool derivatives) {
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
  const double L = robot.L;
  SectionJet j;
  j.R = Eigen::Matrix3d::Identity() + c.A * K + c.B * K2;
  j.p = L * Eigen::Vector3d(c.B * u, c.B * v, c.A);
  for (int k = 0; k < 2 && derivatives; ++k) {
    const double dA = 2 * w[k] * c.dA, dB = 2 * w[k] * c.dB;
    j.dR[k] = dA * K + c.A * dK[k] + dB * K2 + c.B * dK2[k];
    j.dp[k] = L * Eigen::Vector3d(dB * u + (k == 0 ? c.B : 0.0), dB * v + (k == 1 ? c.B : 0.0), dA);
  }
  if (robot.sigma != 0.0) {
    j.p += robot.sigma * j.R.col(2);
    for (int k = 0; k < 2 && derivatives; ++k) j.dp[k] += robot.sigma * j.dR[k].col(2);
  }
  if (robot.gamma != 0.0) {
    double cg = std::cos(robot.gamma), sg = std::sin(robot.gamma);
    Eigen::Matrix3d rz;
    rz << cg, -sg, 0, sg, cg, 0, 0, 0, 1;
    j.R = (j.R * rz).eval();
    for (int k = 0; k < 2 && derivatives; ++k) j.dR[k] = (j.dR[k] * rz).eval();
  }
  return j;
}

}  // namespace

Bending bendingOfLengths(const ArmLengths& l, double r) {
  Bending w;
  for (int i = 0; i < kSections; ++i) {
    w[2 * i] = (2.0 * l[i][0] - l[i][1]) / (std::sqrt(3.0) * r);
    w[2 * i + 1] = l[i][1] / r;
  }
  return w;
}

ArmLengths lengthsOfBending(const Bending& w, double r) {
  ArmLengths l;
  for (int i = 0; i < kSections; ++i) {
    double l2 = r * w[2 * i + 1];
    l[i] = {0.5 * (std::sqrt(3.0) * r * w[2 * i] + l2), l2};
  }
  return l;
}

Eigen::Vector3d tipOf(const Bending& w, const RobotDescription& robot) {
  SectionJet s[kSections];
  for (int i = 0; i < kSections; ++i) s[i] = sectionJet(w[2 * i], w[2 * i + 1], robot, false);
  return s[0].R * (s[1].R * s[2].p + s[1].p) + s[0].p;
}

TipJet tipJet(const Bending& w, const RobotDescription& robot) {
  SectionJet s[kSections];
  for (int i = 0; i < kSections; ++i) s[i] = sectionJet(w[2 * i], w[2 * i + 1], robot, true);
  const Eigen::Matrix3d R12 = s[0].R * s[1].R;
  const Eigen::Vector3d tail2 = s[1].R * s[2].p + s[1].p;  // section 3's tip in section 2's base frame
  TipJet t;
  t.tip = s[0].R * tail2 + s[0].p;
  for (int k = 0; k < 2; ++k) {
    t.J.col(k) = s[0].dR[k] * tail2 + s[0].dp[k];
    t.J.col(2 + k) = s[0].R * (s[1].dR[k] * s[2].p + s[1].dp[k]);
    t.J.col(4 + k) = R12 * s[2].dp[k];
  }
  return t;
}

TangentJet tangentJet(const Bending& w, const RobotDescription& robot) {
  SectionJet s[kSections];
  for (int i = 0; i < kSections; ++i) s[i] = sectionJet(w[2 * i], w[2 * i + 1], robot, true);
  const Eigen::Vector3d z3 = s[2].R.col(2);  // Rz(gamma) on the right leaves the z axis
  const Eigen::Vector3d z23 = s[1].R * z3;
  const Eigen::Matrix3d R12 = s[0].R * s[1].R;
  TangentJet t;
  t.tangent = s[0].R * z23;
  for (int k = 0; k < 2; ++k) {
    t.J.col(k) = s[0].dR[k] * z23;
    t.J.col(2 + k) = s[0].R * (s[1].dR[k] * z3);
    t.J.col(4 + k) = R12 * s[2].dR[k].col(2);
  }
  return t;
}

}  // namespace roadmap::refine
