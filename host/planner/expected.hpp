#pragma once
// Errors as values: every stage returns either its result or an Error whose text names the
// place (file:line and field) and the offending value, so a refusal can be acted on.

#include <string>
#include <utility>
#include <variant>

namespace rig {

struct Error {
    std::string where;   // "task.toml:12: path.corners[1]" or a stage name
    std::string message; // what is wrong, with the value
    std::string text() const { return where.empty() ? message : where + ": " + message; }
};

template <class T> class Expected {
public:
    Expected(T value) : v_(std::move(value)) {}
    Expected(Error error) : v_(std::move(error)) {}
    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }
    const T &value() const { return std::get<0>(v_); }
    T &value() { return std::get<0>(v_); }
    const T *operator->() const { return &value(); }
    T *operator->() { return &value(); }
    const Error &error() const { return std::get<1>(v_); }

private:
    std::variant<T, Error> v_;
};

} // namespace rig
