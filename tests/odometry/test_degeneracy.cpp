// Degenerate geometry (odometry/src/degeneracy.hpp): the translation information of synthetic factor sets
// against its analytic eigenvalues and directions; the position-projected lidar factors (Jacobians against
// central differences, invariance along the degenerate directions); the accelerometer-bias hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "degeneracy.hpp"
#include "slict/interfaces/lie.hpp"

namespace slict::odometry {
namespace {

using Eigen::Vector3d;

/// A straight corridor along x: walls y = +-w (normal y), floor and ceiling z = +-h (normal z), factor
/// points on a grid symmetric about the origin so that the rotation coupling H_tr vanishes.
std::vector<LidarConstraint> corridor(double w, double h, double wall_score, double floor_score) {
  std::vector<LidarConstraint> out;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const double x = 0.5 * i, t = 0.2 * j;
      for (double side : {-1.0, 1.0}) {
        out.push_back({Vector3d(x, side * w, t * h), Vector3d::UnitY() * side, wall_score});
        out.push_back({Vector3d(x, t * w, side * h), Vector3d::UnitZ(), floor_score});
      }
    }
  }
  return out;
}

TEST(Degeneracy, CorridorHasOneDegenerateDirectionAlongItsAxis) {
  const auto c = corridor(1.2, 1.4, 0.9, 0.5);
  const DegeneracyAnalysis a = analyse_lidar_degeneracy(c, 0.02);
  // Analytic: H_tt = diag(0, sum over wall factors of score^2, sum over floor factors), H_tr = 0.
  const double walls = 2 * 21 * 5 * 0.9 * 0.9, floors = 2 * 21 * 5 * 0.5 * 0.5;
  EXPECT_NEAR(a.eigenvalues[0], 0.0, 1e-9);
  EXPECT_NEAR(a.eigenvalues[1], floors, 1e-9);
  EXPECT_NEAR(a.eigenvalues[2], walls, 1e-9);
  EXPECT_NEAR(a.shares[1], floors / (walls + floors), 1e-12);
  EXPECT_NEAR(a.shares[2], walls / (walls + floors), 1e-12);
  EXPECT_EQ(a.factors, c.size());
  EXPECT_EQ(a.degenerate_directions, 1);
  EXPECT_TRUE(a.degenerate());
  EXPECT_NEAR(std::abs(a.weakest_direction().x()), 1.0, 1e-12);
  const Eigen::Matrix3d P_expected = Eigen::Vector3d(0, 1, 1).asDiagonal();
  EXPECT_LT((a.projector - P_expected).norm(), 1e-12);
  // Above the floor's share the threshold takes a second direction (z), never the walls'.
  const DegeneracyAnalysis b = analyse_lidar_degeneracy(c, 0.3);
  EXPECT_EQ(b.degenerate_directions, 2);
  EXPECT_LT((b.projector - Eigen::Matrix3d(Eigen::Vector3d(0, 1, 0).asDiagonal())).norm(), 1e-12);
}

TEST(Degeneracy, ClosedRoomIsNotDegenerateAndTheAnswerDoesNotDependOnWhereItIs) {
  auto room = corridor(1.2, 1.4, 1.0, 1.0);
  for (int j = -2; j <= 2; ++j) {
    for (int k = -2; k <= 2; ++k) {
      for (double side : {-1.0, 1.0}) room.push_back({Vector3d(side * 5.0, 0.2 * j, 0.3 * k), Vector3d::UnitX(), 1.0});
    }
  }
  const DegeneracyAnalysis a = analyse_lidar_degeneracy(room, 0.02);
  EXPECT_FALSE(a.degenerate());
  EXPECT_NEAR(a.eigenvalues[0], 50.0, 1e-9);  // the end walls: 2 x 25 factors of score 1
  EXPECT_NEAR(a.shares[0], 50.0 / (210 + 210 + 50), 1e-12);
  EXPECT_NEAR(a.shares.sum(), 1.0, 1e-12);  // no rotation coupling here
  EXPECT_LT((a.projector - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  // A rigid motion of the whole scene (rotation and translation) rotates the eigenvectors with it and
  // leaves the eigenvalues alone: the analysis is about the scene, not its coordinates.
  const Eigen::Matrix3d R = lie::exp_so3(Vector3d(0.3, -0.5, 1.1));
  auto moved = room;
  for (auto& k : moved) {
    k.point_world = R * k.point_world + Vector3d(100, -40, 7);
    k.normal = R * k.normal;
  }
  const DegeneracyAnalysis b = analyse_lidar_degeneracy(moved, 0.02);
  EXPECT_LT((a.eigenvalues - b.eigenvalues).norm(), 1e-8);
  EXPECT_NEAR(std::abs(b.weakest_direction().dot(R * a.weakest_direction())), 1.0, 1e-9);
}

TEST(Degeneracy, TranslationThatARotationCanAbsorbIsJudgedByTheSchurComplement) {
  // Two clusters of points on planes of normal y, at x = +L (score 1) and x = -L (score 1/2). A
  // translation along y moves both; a rotation about z moves them in opposite directions, so part of
  // the translation information is shared with the rotation: analytically, with N points per cluster,
  // H_yy = 1.25 N, H_y,rz = 0.75 N L, H_rz,rz = 1.25 N L^2, Schur = 1.25 N - 0.45 N = 0.8 N.
  const double L = 3.0;
  const int N = 40;
  std::vector<LidarConstraint> c;
  for (int i = 0; i < N; ++i) {
    const double z = 0.05 * (i - 0.5 * (N - 1));
    c.push_back({Vector3d(L, 0, z), Vector3d::UnitY(), 1.0});
    c.push_back({Vector3d(-L, 0, -z), Vector3d::UnitY(), 0.5});
  }
  const DegeneracyAnalysis a = analyse_lidar_degeneracy(c, 0.1);
  EXPECT_NEAR(a.eigenvalues[2], 0.8 * N, 1e-9);  // H_tt alone would say 1.25 N
  EXPECT_NEAR(a.shares[2], 0.8 / 1.25, 1e-12);
  EXPECT_NEAR(std::abs(a.eigenvectors.col(2).y()), 1.0, 1e-12);
  EXPECT_NEAR(a.eigenvalues[0], 0.0, 1e-9);
  EXPECT_NEAR(a.eigenvalues[1], 0.0, 1e-9);
  EXPECT_EQ(a.degenerate_directions, 2);
}

TEST(Degeneracy, NoFactorsMeansEveryDirectionIsDegenerate) {
  const DegeneracyAnalysis a = analyse_lidar_degeneracy({}, 0.02);
  EXPECT_EQ(a.degenerate_directions, 3);
  EXPECT_EQ(a.factors, 0u);
  EXPECT_LT(a.projector.norm(), 1e-15);
}

// --- PositionProjectedFactor ---

std::vector<double> pose_block(const Eigen::Quaterniond& q, const Vector3d& p) {
  return {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
}

using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;

Eigen::VectorXd evaluate(const ceres::CostFunction& f, const std::vector<double>& a, const std::vector<double>& b,
                         RowJacobian* ja = nullptr, RowJacobian* jb = nullptr) {
  const double* params[] = {a.data(), b.data()};
  Eigen::VectorXd r(f.num_residuals());
  if (ja) {
    ja->resize(f.num_residuals(), 7);
    jb->resize(f.num_residuals(), 7);
    double* jac[] = {ja->data(), jb->data()};
    EXPECT_TRUE(f.Evaluate(params, r.data(), jac));
  } else {
    EXPECT_TRUE(f.Evaluate(params, r.data(), nullptr));
  }
  return r;
}

/// Central differences through PoseManifold::Plus against the analytic Jacobians (row-major, 7 columns).
void expect_jacobians_match(const ceres::CostFunction& f, const std::vector<double>& A, const std::vector<double>& B) {
  const PoseManifold pm;
  const Eigen::Index nr = f.num_residuals();
  RowJacobian ja, jb;
  evaluate(f, A, B, &ja, &jb);
  const double h = 1e-6;
  for (int blk = 0; blk < 2; ++blk) {
    for (int k = 0; k < 6; ++k) {
      double delta[6] = {0, 0, 0, 0, 0, 0};
      Eigen::VectorXd r[2];
      for (int sign = 0; sign < 2; ++sign) {
        delta[k] = sign == 0 ? h : -h;
        std::vector<double> moved(7);
        pm.Plus((blk == 0 ? A : B).data(), delta, moved.data());
        r[sign] = blk == 0 ? evaluate(f, moved, B) : evaluate(f, A, moved);
      }
      for (Eigen::Index i = 0; i < nr; ++i) {
        const double numeric = (r[0][i] - r[1][i]) / (2 * h);
        const double analytic = (blk == 0 ? ja : jb)(i, k);
        EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "block " << blk << " tangent " << k << " residual " << i;
      }
    }
    for (Eigen::Index i = 0; i < nr; ++i) EXPECT_EQ((blk == 0 ? ja : jb)(i, 6), 0.0);
  }
}

/// Two poses, a degenerate direction d with its projector P, linearisation positions 0.3 m away (so the
/// projection matters), and `count` points between the poses (weights that put some residuals beyond a
/// Huber threshold of 20).
struct ProjectionCase {
  Eigen::Quaterniond qa, qb;
  Vector3d pa, pb, d, p0a, p0b;
  Eigen::Matrix3d P;
  std::vector<PointToSurfelBatchFactor::Item> items;
};

ProjectionCase random_projection_case(std::mt19937& rng, double turn, int count) {
  std::uniform_real_distribution<double> u(-1, 1);
  ProjectionCase c;
  c.qa = lie::exp_quat(Vector3d(u(rng), u(rng), u(rng)));
  c.qb = c.qa * lie::exp_quat(turn * Vector3d(u(rng), u(rng), u(rng)));
  c.pa = 10 * Vector3d(u(rng), u(rng), u(rng));
  c.pb = c.pa + Vector3d(u(rng), u(rng), u(rng));
  c.d = Vector3d(u(rng), u(rng), u(rng)).normalized();
  c.P = Eigen::Matrix3d::Identity() - c.d * c.d.transpose();
  c.p0a = c.pa + 0.3 * Vector3d(u(rng), u(rng), u(rng));
  c.p0b = c.pb + 0.3 * Vector3d(u(rng), u(rng), u(rng));
  for (int i = 0; i < count; ++i) {
    c.items.push_back({20 * Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng)).normalized(),
                       Vector3d(u(rng), u(rng), u(rng)), 0.5 * (u(rng) + 1), 1.5});
  }
  return c;
}

TEST(PositionProjectedFactor, JacobiansMatchNumericAndDegenerateMotionIsInvisible) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    // One point (eq. 7) and a batch of points with the Huber loss inside (some residuals beyond it).
    const ProjectionCase c = random_projection_case(rng, 0.5, 5);
    const auto& [qa, qb, pa, pb, d, p0a, p0b, P, items] = c;
    const auto& it = items.front();
    std::vector<std::pair<std::unique_ptr<ceres::CostFunction>, std::unique_ptr<ceres::CostFunction>>> cases;
    cases.emplace_back(std::make_unique<PointToSurfelFactor>(it.f_body, it.s, it.normal, it.mean, it.weight),
                       std::make_unique<PointToSurfelFactor>(it.f_body, it.s, it.normal, it.mean, it.weight));
    cases.emplace_back(std::make_unique<PointToSurfelBatchFactor>(items, 20.0),
                       std::make_unique<PointToSurfelBatchFactor>(items, 20.0));
    for (auto& [plain, copy] : cases) {
      const PositionProjectedFactor projected(std::move(copy), P, p0a, p0b);
      ASSERT_EQ(projected.num_residuals(), plain->num_residuals());
      const auto A = pose_block(qa, pa), B = pose_block(qb, pb);
      // Equal to the wrapped factor at the projected positions.
      const auto Ap = pose_block(qa, p0a + P * (pa - p0a)), Bp = pose_block(qb, p0b + P * (pb - p0b));
      const auto r = evaluate(projected, A, B), r_plain = evaluate(*plain, Ap, Bp);
      EXPECT_LT((r - r_plain).cwiseAbs().maxCoeff(), 1e-12);
      // Moving both states along d changes nothing.
      const auto r_moved = evaluate(projected, pose_block(qa, pa + 2.0 * d), pose_block(qb, pb - 0.7 * d));
      EXPECT_LT((r_moved - r).cwiseAbs().maxCoeff(), 1e-9);
      expect_jacobians_match(projected, A, B);
      // No information along d: every row's position Jacobian is orthogonal to it.
      RowJacobian ja, jb;
      evaluate(projected, A, B, &ja, &jb);
      EXPECT_LT((ja.leftCols<3>() * d).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((jb.leftCols<3>() * d).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(PositionProjectedFactor, OverCompressedRowsKeepsThePerPointCostGradientAndGaussNewtonMatrix) {
  // The estimator projects the compressed batch (factors.hpp Rows::kCompressed): the projection is linear
  // in the Jacobian, so J^T J, J^T r and the cost must be those of the projected per-point rows.
  std::mt19937 rng(6);
  for (int trial = 0; trial < 10; ++trial) {
    const ProjectionCase c = random_projection_case(rng, 0.05, 80);
    const auto& [qa, qb, pa, pb, d, p0a, p0b, P, items] = c;
    const PositionProjectedFactor each(std::make_unique<PointToSurfelBatchFactor>(items, 20.0), P, p0a, p0b);
    const PositionProjectedFactor compressed(
        std::make_unique<PointToSurfelBatchFactor>(items, 20.0, PointToSurfelBatchFactor::Rows::kCompressed), P, p0a,
        p0b);
    ASSERT_EQ(compressed.num_residuals(), PointToSurfelBatchFactor::kCompressedRows);
    const auto A = pose_block(qa, pa), B = pose_block(qb, pb);
    RowJacobian ea, eb, ca, cb;
    const Eigen::VectorXd re = evaluate(each, A, B, &ea, &eb), rc = evaluate(compressed, A, B, &ca, &cb);
    Eigen::MatrixXd Je(re.size(), 14), Jc(rc.size(), 14);
    Je << ea, eb;
    Jc << ca, cb;
    EXPECT_NEAR(rc.squaredNorm(), re.squaredNorm(), 1e-12 * re.squaredNorm());
    EXPECT_LT((Jc.transpose() * rc - Je.transpose() * re).norm(), 1e-11 * (Je.transpose() * re).norm());
    EXPECT_LT((Jc.transpose() * Jc - Je.transpose() * Je).norm(), 1e-11 * (Je.transpose() * Je).norm());
    // No information along d in the compressed rows either.
    EXPECT_LT((ca.leftCols<3>() * d).cwiseAbs().maxCoeff(), 1e-9 * ca.cwiseAbs().maxCoeff());
    EXPECT_LT((cb.leftCols<3>() * d).cwiseAbs().maxCoeff(), 1e-9 * cb.cwiseAbs().maxCoeff());
  }
}

TEST(PositionProjectedFactor, LeftAsItIsWhenNothingIsDegenerate) {
  const auto A = pose_block(Eigen::Quaterniond::Identity(), Vector3d(1, 2, 3));
  DegeneracyAnalysis none;
  auto* plain = new PointToSurfelFactor(Vector3d(4, 0, 1), 0.2, Vector3d::UnitX(), Vector3d(6, 0, 0), 2.0);
  const std::unique_ptr<ceres::CostFunction> same(project_positions(plain, none, A.data(), A.data()));
  EXPECT_EQ(same.get(), plain);
  EXPECT_NEAR(evaluate(*same, A, A)[0], 2.0 * (4 + 1 - 6), 1e-12);
  DegeneracyAnalysis corridor_like;
  corridor_like.degenerate_directions = 1;
  corridor_like.projector = Eigen::Vector3d(0, 1, 1).asDiagonal();
  const std::unique_ptr<ceres::CostFunction> projected(project_positions(
      new PointToSurfelFactor(Vector3d(4, 0, 1), 0.2, Vector3d::UnitX(), Vector3d(6, 0, 0), 2.0), corridor_like,
      A.data(), A.data()));
  ASSERT_NE(dynamic_cast<PositionProjectedFactor*>(projected.get()), nullptr);
  // The normal lies along the degenerate x: the factor keeps its value but no longer moves the states in x.
  const auto A_moved = pose_block(Eigen::Quaterniond::Identity(), Vector3d(1.5, 2, 3));
  EXPECT_NEAR(evaluate(*projected, A_moved, A_moved)[0], 2.0 * (4 + 1 - 6), 1e-12);
}

TEST(AccelBiasHoldFactor, WeighsOnlyTheBiasAlongTheDirection) {
  const Vector3d d = Vector3d(1, 2, -2).normalized(), hold(0.01, -0.02, 0.03);
  const AccelBiasHoldFactor f(d, hold, 1e-3);
  double sb[9] = {5, 6, 7, 0.1, 0.2, 0.3, 0.04, -0.05, 0.06};  // v, b_g, b_a: only b_a matters
  const double* params[] = {sb};
  double r = 0, J[9];
  double* jac[] = {J};
  ASSERT_TRUE(f.Evaluate(params, &r, jac));
  EXPECT_NEAR(r, d.dot(Vector3d(0.04, -0.05, 0.06) - hold) / 1e-3, 1e-9);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(J[i], 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(J[6 + i], d[i] / 1e-3, 1e-9);
  // A bias change perpendicular to d is free.
  const Vector3d perp = d.cross(Vector3d::UnitX()).normalized();
  double sb2[9];
  std::copy(sb, sb + 9, sb2);
  for (int i = 0; i < 3; ++i) sb2[6 + i] += 0.5 * perp[i];
  const double* params2[] = {sb2};
  double r2 = 0;
  ASSERT_TRUE(f.Evaluate(params2, &r2, nullptr));
  EXPECT_NEAR(r2, r, 1e-9);
}

}  // namespace
}  // namespace slict::odometry
