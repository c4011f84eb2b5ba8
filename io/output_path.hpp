// The one rule every file a command writes obeys (docs/cli.md, "Outputs"): an output never
// resolves to anything the command reads — the same file (device and inode), the same canonical
// path where it does not exist yet, or a path inside a folder it reads — and an existing output
// is replaced only when the user allowed it (--force), never when it is an input. A command
// declares its inputs and checks each output before doing any work.
#pragma once

#include <string>
#include <vector>

#include <synergy/io/text_file.hpp>

namespace synergy::io {

class OutputGuard {
 public:
  /// `command` begins every message ("export"); `replace` is the user's --force.
  OutputGuard(std::string command, bool replace);

  /// A file (or folder) the command reads, existing or not; `what` says what it is in messages:
  /// "is <what> (<path>)", e.g. "the archive this command reads".
  void input(const std::string& path, const std::string& what);
  /// A folder the command reads together with everything inside it (an archive's runs folder).
  void input_tree(const std::string& folder, const std::string& what);

  /// Checks the file written for `flag` ("--csv"; empty for a positional argument) and remembers
  /// it, so that a later output naming the same file is refused too. Throws IoError:
  /// "export: --csv A.h5: is the archive this command reads (A.h5); choose another output",
  /// "export: --csv x.csv: exists already; pass --force to replace it".
  void output(const std::string& flag, const std::string& path);
  /// Checks a folder the command writes files into (report --plots): it is no input and lies in
  /// none, it is not a file, and without --force it is absent or empty.
  void output_folder(const std::string& flag, const std::string& path);
  /// Checks an output that a writer of its own may find existing (an archive the writer extends
  /// or resumes): only the no-input rule applies.
  void output_allowing_existing(const std::string& flag, const std::string& path);

  bool replace() const { return replace_; }
  /// What the writers do with an output that appeared after the check.
  ExistingOutput existing() const { return replace_ ? ExistingOutput::kReplace : ExistingOutput::kRefuse; }

 private:
  struct Entry {
    std::string path;       // as given, for messages
    std::string canonical;  // weakly canonical, absolute
    bool exists = false;
    unsigned long long dev = 0, ino = 0;
    bool tree = false;
    std::string what;
  };
  static Entry describe(const std::string& path, bool tree, const std::string& what);
  [[noreturn]] void refuse(const std::string& flag, const std::string& path, const std::string& problem) const;
  void check_inputs(const std::string& flag, const std::string& path) const;

  std::string command_;
  bool replace_;
  std::vector<Entry> inputs_;
  std::vector<Entry> outputs_;
};

}  // namespace synergy::io
