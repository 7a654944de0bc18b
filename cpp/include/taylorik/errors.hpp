// Exception types of taylorik. The Python bindings translate each one to the
// Python class of the same name (rooted at taylorik.TaylorIKError).
#pragma once

#include <stdexcept>
#include <string>

namespace taylorik {

/// Root of every error taylorik throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The caller passed a value outside what is accepted (Python: ValueError too).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A URDF could not be read or does not describe a usable chain.
class UrdfError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// The URDF file does not exist or cannot be opened (Python: FileNotFoundError too).
class UrdfFileNotFound : public UrdfError {
 public:
  using UrdfError::UrdfError;
};

}  // namespace taylorik
