#include "slict/interfaces/status.hpp"

namespace slict {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kNotFound: return "not found";
    case ErrorCode::kCorrupt: return "corrupt";
    case ErrorCode::kTruncated: return "truncated";
    case ErrorCode::kUnsupported: return "unsupported";
    case ErrorCode::kIo: return "i/o error";
    case ErrorCode::kFailed: return "failed";
  }
  return "error";
}

std::string Error::to_string() const { return std::string(slict::to_string(code)) + ": " + message; }

}  // namespace slict
