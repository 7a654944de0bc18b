// Numbers in error messages, six significant digits. Internal.
#pragma once

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace taylorik::detail {

inline std::string str(double v, int digits = 6) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

inline std::string vec_str(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  os << "]";
  return os.str();
}

}  // namespace taylorik::detail
