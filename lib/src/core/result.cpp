#include "texkit/core/result.h"

namespace texkit {

std::string_view to_string(ErrorCode code) {
    switch (code) {
    case ErrorCode::Ok: return "ok";
    case ErrorCode::InvalidArgument: return "invalid-argument";
    case ErrorCode::InputNotFound: return "input-not-found";
    case ErrorCode::InputUnreadable: return "input-unreadable";
    case ErrorCode::UnsupportedInput: return "unsupported-input";
    case ErrorCode::NonFiniteData: return "non-finite-data";
    case ErrorCode::OutputError: return "output-error";
    case ErrorCode::ResourceLimit: return "resource-limit";
    case ErrorCode::Cancelled: return "cancelled";
    case ErrorCode::Internal: return "internal";
    }
    return "internal";
}

}  // namespace texkit
