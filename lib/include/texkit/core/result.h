// texkit/core/result.h: the library's error reporting.
//
// Every fallible library call returns a [[nodiscard]] Status or Result<T>. The library
// never exits the process and never prints; the caller decides what an error means
// (the CLIs map ErrorCode to an exit code, see tools/common/cli.h and docs/cli.md).
// Programmer errors (a view used out of bounds) are debug asserts, not Status values.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class ErrorCode {
    Ok = 0,
    InvalidArgument,   // an option or parameter is out of range or inconsistent
    InputNotFound,     // the input path does not exist (or is a directory)
    InputUnreadable,   // the input exists but is empty, truncated, corrupt or unknown
    UnsupportedInput,  // readable, but of a kind this operation does not handle
    NonFiniteData,     // NaN or Inf texels found and the policy is to refuse them
    OutputError,       // the output cannot be created, written or renamed into place
    ResourceLimit,     // the job would exceed a size or memory limit
    Cancelled,         // the caller's progress callback asked to stop
    Internal,          // a bug: please report
};

// Stable lower-case names ("invalid-argument", ...) for JSON reports.
std::string_view to_string(ErrorCode code);

struct Error {
    Error() = default;
    Error(ErrorCode c, std::string m, std::string opt = {})
        : code(c), message(std::move(m)), option(std::move(opt)) {}

    ErrorCode code = ErrorCode::Internal;
    std::string message;  // one line, names the file and the problem in the library's terms
    // The options field the failure is about, by its name in the options struct
    // ("nan", "height_channel", "max_levels", ...), or empty. The message never names a
    // CLI flag; a caller maps this field to its own name for it (the CLIs add the flag).
    std::string option;
};

class [[nodiscard]] Status {
public:
    Status() = default;  // success
    Status(Error e) : m_error(std::move(e)) {}
    Status(ErrorCode code, std::string message) : m_error{code, std::move(message)} {}

    bool ok() const { return m_error.code == ErrorCode::Ok; }
    explicit operator bool() const { return ok(); }
    ErrorCode code() const { return m_error.code; }
    const std::string& message() const { return m_error.message; }
    const std::string& option() const { return m_error.option; }
    const Error& error() const { return m_error; }

private:
    Error m_error{ErrorCode::Ok, {}};
};

// A value or an Error. Access value() only after checking ok().
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : m_v(std::move(value)) {}
    Result(Error e) : m_v(std::move(e)) {}
    Result(Status s) : m_v(s.error()) {}  // s must not be ok()
    Result(ErrorCode code, std::string message) : m_v(Error{code, std::move(message)}) {}

    bool ok() const { return std::holds_alternative<T>(m_v); }
    explicit operator bool() const { return ok(); }
    T& value() & { return std::get<T>(m_v); }
    const T& value() const& { return std::get<T>(m_v); }
    T&& value() && { return std::get<T>(std::move(m_v)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const Error& error() const { return std::get<Error>(m_v); }
    Status status() const { return ok() ? Status() : Status(error()); }

private:
    std::variant<T, Error> m_v;
};

}  // namespace texkit
TEXKIT_PUBLIC_END
