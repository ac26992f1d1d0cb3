#pragma once
// Input problems, collected rather than thrown one at a time, each tied to a JSON pointer.
#include <stdexcept>
#include <string>
#include <vector>

namespace sphlab {

/// Process exit codes, one per kind of outcome (documented in docs/scene-format.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,
  kExitBadInput = 2,
  kExitUnstable = 3,
  kExitInterrupted = 4,
  kExitStudyFailures = 5,  ///< a study finished, some of its runs failed
};

struct InputIssue {
  std::string pointer;  ///< JSON pointer ("/models/viscosity/0/alpha") or "line L, column C"
  std::string message;  ///< what is wrong
  std::string fix;      ///< what to do about it (may be empty)
  std::string str() const;
};

/// Collects issues while a scene is checked; thrown as InputError when not empty.
class IssueList {
 public:
  void add(std::string pointer, std::string message, std::string fix = {});
  bool empty() const { return issues_.empty(); }
  const std::vector<InputIssue>& items() const { return issues_; }
  void throw_if_any() const;

 private:
  std::vector<InputIssue> issues_;
};

/// Bad user input: every issue found, formatted one per line. Exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<InputIssue> issues);
  InputError(std::string pointer, std::string message, std::string fix = {});
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::vector<InputIssue> issues_;
};

/// Levenshtein edit distance.
std::size_t edit_distance(const std::string& a, const std::string& b);
/// "; did you mean 'x'?" for the closest candidate within a few edits, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);
/// "a, b, c"
std::string join(const std::vector<std::string>& words, const std::string& sep = ", ");

}  // namespace sphlab
