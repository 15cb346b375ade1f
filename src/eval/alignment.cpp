#include "eval/alignment.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <stdexcept>

namespace ilslam {

Alignment alignPoints(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& data,
                      bool with_scale) {
  if (model.size() != data.size()) throw std::invalid_argument("alignPoints: point sets differ in size");
  if (model.empty()) throw std::invalid_argument("alignPoints: no points");
  const double n = static_cast<double>(model.size());
  Eigen::Vector3d mu_m = Eigen::Vector3d::Zero(), mu_d = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < model.size(); ++k) {
    mu_m += model[k];
    mu_d += data[k];
  }
  mu_m /= n;
  mu_d /= n;
  // Cross-covariance of the centred sets: W = sum (d - mu_d)(m - mu_m)^T.
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  double var_m = 0;
  for (std::size_t k = 0; k < model.size(); ++k) {
    const Eigen::Vector3d m = model[k] - mu_m;
    W += (data[k] - mu_d) * m.transpose();
    var_m += m.squaredNorm();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;  // no reflection
  Alignment a;
  a.rotation = svd.matrixU() * S * svd.matrixV().transpose();
  if (with_scale && var_m > 0) a.scale = (svd.singularValues().asDiagonal() * S).trace() / var_m;
  a.translation = mu_d - a.scale * a.rotation * mu_m;
  return a;
}

}  // namespace ilslam
