#include "uav_indoor_nav/flow/plane_homography.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace uav_indoor_nav {
namespace flow {

const char* methodName(TranslationMethod m) {
  switch (m) {
    case TranslationMethod::kPaper: return "paper";
    case TranslationMethod::kConstrained: return "constrained";
    case TranslationMethod::kJoint: return "joint";
  }
  return "?";
}

bool methodFromName(const std::string& name, TranslationMethod* m) {
  if (name == "paper") *m = TranslationMethod::kPaper;
  else if (name == "constrained") *m = TranslationMethod::kConstrained;
  else if (name == "joint") *m = TranslationMethod::kJoint;
  else return false;
  return true;
}

const char* rotationSourceName(RotationSource s) {
  return s == RotationSource::kGyro ? "gyro" : "attitude";
}

bool rotationSourceFromName(const std::string& name, RotationSource* s) {
  if (name == "attitude") *s = RotationSource::kAttitude;
  else if (name == "gyro") *s = RotationSource::kGyro;
  else return false;
  return true;
}

Eigen::Matrix3d euclideanHomography(const Eigen::Matrix3d& H, const Points2d& x1) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H);
  Eigen::Matrix3d He = H / svd.singularValues()(1);
  // Positive depth: the third component of H x1 is Z2/Z1 > 0 for a point in front of both.
  int positive = 0;
  for (const auto& p : x1) positive += (He.row(2).dot(Eigen::Vector3d(p.x(), p.y(), 1.0)) > 0.0);
  if (2 * positive < static_cast<int>(x1.size())) He = -He;
  return He;
}

Eigen::Vector3d translationFromHomography(const Eigen::Matrix3d& H, const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& N, double d) {
  return d * (H - R) * N;  // eq. 12
}

Eigen::Matrix3d planeHomography(const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                                const Eigen::Vector3d& N, double d) {
  return R + T * N.transpose() / d;  // eq. 9
}

double transferError(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d y = H * Eigen::Vector3d(x1.x(), x1.y(), 1.0);
  return (y.head<2>() / y.z() - x2).norm();
}

bool ransacHomography(const Points2d& x1, const Points2d& x2, double threshold, int iterations,
                      unsigned seed, Eigen::Matrix3d* H, std::vector<unsigned char>* inliers) {
  if (x1.size() < 4 || x1.size() != x2.size()) return false;
  std::vector<cv::Point2d> a(x1.size()), b(x2.size());
  for (std::size_t i = 0; i < x1.size(); ++i) {
    a[i] = cv::Point2d(x1[i].x(), x1[i].y());
    b[i] = cv::Point2d(x2[i].x(), x2[i].y());
  }
  cv::theRNG() = cv::RNG(seed);  // deterministic RANSAC
  cv::Mat mask;
  cv::Mat h = cv::findHomography(a, b, cv::RANSAC, threshold, mask, iterations, 0.999);
  if (h.empty()) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*H)(r, c) = h.at<double>(r, c);
  if (!H->allFinite()) return false;
  inliers->assign(mask.ptr<unsigned char>(), mask.ptr<unsigned char>() + mask.total());
  return true;
}

namespace {

// Symmetric transfer error of one pair under the row-major homography h[9]: the forward
// map in image 2 and the backward map (adjugate = inverse up to scale) in image 1.
template <typename T>
void symmetricTransfer(const T* h, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double w,
                       T* r) {
  const T x = h[0] * a.x() + h[1] * a.y() + h[2];
  const T y = h[3] * a.x() + h[4] * a.y() + h[5];
  const T z = h[6] * a.x() + h[7] * a.y() + h[8];
  r[0] = w * (x / z - b.x());
  r[1] = w * (y / z - b.y());
  // adj(H) rows
  const T i0 = h[4] * h[8] - h[5] * h[7], i1 = h[2] * h[7] - h[1] * h[8], i2 = h[1] * h[5] - h[2] * h[4];
  const T i3 = h[5] * h[6] - h[3] * h[8], i4 = h[0] * h[8] - h[2] * h[6], i5 = h[2] * h[3] - h[0] * h[5];
  const T i6 = h[3] * h[7] - h[4] * h[6], i7 = h[1] * h[6] - h[0] * h[7], i8 = h[0] * h[4] - h[1] * h[3];
  const T u = i0 * b.x() + i1 * b.y() + i2;
  const T v = i3 * b.x() + i4 * b.y() + i5;
  const T s = i6 * b.x() + i7 * b.y() + i8;
  r[2] = w * (u / s - a.x());
  r[3] = w * (v / s - a.y());
}

struct HomographyCost {
  Eigen::Vector2d a, b;
  double w;
  template <typename T>
  bool operator()(const T* h, T* r) const {
    symmetricTransfer(h, a, b, w, r);
    return true;
  }
};

// H = Rw R0 + T N^T / d, Rw = exp(w) (w = 0 and fixed for the constrained estimator).
template <typename T>
void composeH(const Eigen::Matrix3d& R0, const Eigen::Vector3d& N, double d, const T* t,
              const T* w, T* h) {
  T Rw[9];
  if (w) {
    ceres::AngleAxisToRotationMatrix(w, ceres::RowMajorAdapter3x3(Rw));
  } else {
    for (int i = 0; i < 9; ++i) Rw[i] = T(i % 4 == 0 ? 1.0 : 0.0);
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      T acc = T(0.0);
      for (int k = 0; k < 3; ++k) acc += Rw[3 * r + k] * R0(k, c);
      h[3 * r + c] = acc + t[r] * (N(c) / d);
    }
}

// One correspondence (a in the first image, b in the second) and the plane-induced H's prior
// parts; residual: the symmetric transfer error of H(t) (rotation fixed) or H(t, rot).
struct PlaneCorrespondence {
  Eigen::Vector2d a, b;
  double w;
  Eigen::Matrix3d R0;
  Eigen::Vector3d N;
  double d;
  template <typename T>
  bool residual(const T* t, const T* rot, T* r) const {
    T h[9];
    composeH<T>(R0, N, d, t, rot, h);
    symmetricTransfer(h, a, b, w, r);
    return true;
  }
};

struct TranslationCost {
  PlaneCorrespondence c;
  template <typename T>
  bool operator()(const T* t, T* r) const { return c.residual<T>(t, nullptr, r); }
};

struct TranslationRotationCost {
  PlaneCorrespondence c;
  template <typename T>
  bool operator()(const T* t, const T* rot, T* r) const { return c.residual(t, rot, r); }
};

struct RotationPrior {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* rot, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = rot[i] * inv_sigma;
    return true;
  }
};

ceres::Solver::Options solverOptions(int iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = iterations;
  o.num_threads = 1;  // deterministic, one core
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.function_tolerance = 1e-10;
  o.parameter_tolerance = 1e-12;
  o.gradient_tolerance = 1e-14;
  return o;
}

}  // namespace

Eigen::Matrix3d refineHomography(const Eigen::Matrix3d& H0, const Points2d& x1, const Points2d& x2,
                                 const RefineOptions& opt) {
  Eigen::Matrix3d Hn = H0 / H0(2, 2);
  double h[9];
  for (int i = 0; i < 9; ++i) h[i] = Hn(i / 3, i % 3);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss loss(opt.huber);
  for (std::size_t i = 0; i < x1.size(); ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HomographyCost, 4, 9>(
                                 new HomographyCost{x1[i], x2[i], opt.weight}),
                             &loss, h);
  problem.SetManifold(h, new ceres::SubsetManifold(9, {8}));  // H33 held: 8 DoF
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(opt.max_iterations), &problem, &summary);
  Eigen::Matrix3d H;
  for (int i = 0; i < 9; ++i) H(i / 3, i % 3) = h[i];
  return H;
}

Eigen::Vector3d refineTranslation(const Eigen::Vector3d& T0, const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& N, double d, const Points2d& x1,
                                  const Points2d& x2, const RefineOptions& opt) {
  double t[3] = {T0.x(), T0.y(), T0.z()};
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss loss(opt.huber);
  for (std::size_t i = 0; i < x1.size(); ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TranslationCost, 4, 3>(
                                 new TranslationCost{{x1[i], x2[i], opt.weight, R, N, d}}),
                             &loss, t);
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(opt.max_iterations), &problem, &summary);
  return {t[0], t[1], t[2]};
}

Eigen::Vector3d refineTranslationRotation(const Eigen::Vector3d& T0, const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& N, double d, const Points2d& x1,
                                          const Points2d& x2, const RefineOptions& opt,
                                          double rotation_sigma, double pixel_sigma,
                                          Eigen::Matrix3d* R_refined) {
  double t[3] = {T0.x(), T0.y(), T0.z()};
  double w[3] = {0.0, 0.0, 0.0};
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss loss(opt.huber);
  for (std::size_t i = 0; i < x1.size(); ++i)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<TranslationRotationCost, 4, 3, 3>(
            new TranslationRotationCost{{x1[i], x2[i], opt.weight, R, N, d}}),
        &loss, t, w);
  // Prior in the same units as the residuals (pixels): sigma_px / sigma_rot per radian.
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RotationPrior, 3, 3>(
                               new RotationPrior{pixel_sigma / rotation_sigma}),
                           nullptr, w);
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(opt.max_iterations), &problem, &summary);
  if (R_refined) {
    double Rw[9];
    ceres::AngleAxisToRotationMatrix(w, ceres::RowMajorAdapter3x3(Rw));
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = Rw[i];
    *R_refined = M * R;
  }
  return {t[0], t[1], t[2]};
}

MotionEstimate estimateMotion(const Points2d& x1, const Points2d& x2, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& N, double d, double focal,
                              const FlowConfig& cfg, TranslationMethod method) {
  MotionEstimate est;
  if (static_cast<int>(x1.size()) < std::max(4, cfg.min_inliers)) {
    est.message = "too few tracked features";
    return est;
  }
  Eigen::Matrix3d H;
  std::vector<unsigned char> mask;
  if (!ransacHomography(x1, x2, cfg.ransac_px / focal, cfg.ransac_iterations, cfg.ransac_seed, &H,
                        &mask)) {
    est.message = "no homography";
    return est;
  }
  Points2d in1, in2;
  for (std::size_t i = 0; i < x1.size(); ++i)
    if (mask[i]) {
      in1.push_back(x1[i]);
      in2.push_back(x2[i]);
    }
  if (static_cast<int>(in1.size()) < cfg.min_inliers) {
    est.inliers = static_cast<int>(in1.size());
    est.message = "too few homography inliers";
    return est;
  }
  RefineOptions opt;
  opt.weight = focal;
  opt.huber = cfg.huber_px;
  opt.max_iterations = cfg.ceres_iterations;
  Eigen::Matrix3d He = euclideanHomography(H, in1);
  Eigen::Vector3d T = translationFromHomography(He, R, N, d);  // eq. 12, also the initial guess
  Eigen::Matrix3d Hfinal;
  est.R = R;
  const double thr = cfg.ransac_px / focal;
  // Two rounds: refine on the inliers, then re-select them under the refined model (the
  // RANSAC mask belongs to a minimal-sample model and would bias the fit), refine again.
  for (int round = 0; round < 2; ++round) {
    if (round == 1) {
      in1.clear();
      in2.clear();
      for (std::size_t i = 0; i < x1.size(); ++i)
        if (transferError(Hfinal, x1[i], x2[i]) < thr) {
          in1.push_back(x1[i]);
          in2.push_back(x2[i]);
        }
      if (static_cast<int>(in1.size()) < cfg.min_inliers) break;
    }
    switch (method) {
      case TranslationMethod::kPaper:
        He = euclideanHomography(refineHomography(He, in1, in2, opt), in1);
        T = translationFromHomography(He, R, N, d);  // eq. 12
        Hfinal = He;
        break;
      case TranslationMethod::kConstrained:
        T = refineTranslation(T, R, N, d, in1, in2, opt);
        Hfinal = planeHomography(R, T, N, d);
        break;
      case TranslationMethod::kJoint:
        T = refineTranslationRotation(T, R, N, d, in1, in2, opt, cfg.rotationSigma(),
                                      cfg.tracking_sigma_px, &est.R);
        Hfinal = planeHomography(est.R, T, N, d);
        break;
    }
    if (!T.allFinite() || !Hfinal.allFinite()) {
      est.message = "estimate not finite";
      return est;
    }
  }
  // Inliers and RMS residual under the final model.
  double ss = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const double e = transferError(Hfinal, x1[i], x2[i]);
    if (e < thr) {
      ss += e * e;
      ++n;
    }
  }
  est.inliers = n;
  est.residual = n > 0 ? std::sqrt(ss / n) : 0.0;
  est.T = T;
  if (n < cfg.min_inliers) {
    est.message = "too few inliers of the final model";
    return est;
  }
  est.ok = true;
  return est;
}

}  // namespace flow
}  // namespace uav_indoor_nav
