#pragma once
// What a user's names and paths may reach. A run name is one path component, so a run directory is
// always a child of the runs directory the user named; `--force` replaces only what spa-cli wrote
// (a run directory it made, an evaluation's two files), never a folder of the user's own.
// Every check throws std::invalid_argument (spa-cli's exit 2) naming the flag and the value.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace spa {

/// The longest run name: a pack member adds "-s<seed>" (up to 22 characters) to --name, and a
/// directory entry may have 255 bytes on every common file system.
inline constexpr std::size_t kMaxRunNameLength = 200;

/// `value` with every byte outside printable ASCII written as \n, \t, \0 or \xHH, so that a
/// hostile name reads unambiguously in a message (a newline or a NUL would hide what follows).
std::string printable(std::string_view value);

/// "a, b, c and N more": at most `most` entries, each printable(), for a message listing what a
/// directory holds.
std::string list_entries(const std::vector<std::string>& entries, std::size_t most = 12);

/// Throws unless `name` is one path component of letters, digits, '.', '_' and '-', neither "."
/// nor "..", 1 to kMaxRunNameLength characters. `what` names the flag ("--name").
void validate_run_name(std::string_view name, std::string_view what);

/// Throws when `value` is empty or holds a NUL (a path that the file system would cut short).
void validate_user_path(std::string_view value, std::string_view what);

/// The entries under `dir` that are not files spa-cli writes into a run directory, as paths
/// relative to `dir` ("notes.txt", "metrics/mine.csv", "data/"), sorted. A run holds config.json,
/// command.txt, log.txt, pack.json, .lock, results.json, metrics/{train,eval}.csv,
/// checkpoints/*.ckpt, evaluation folders of metrics.json and episodes.csv (eval/, eval-apf/), and
/// the temporaries of their atomic writes (NAME.tmp.PID). Links are never a run's.
std::vector<std::string> foreign_run_entries(const std::filesystem::path& dir);

/// True when `file` holds a run's config.json: a JSON object with env, learner and train sections.
bool is_run_config(const std::filesystem::path& file);

/// Throws unless the existing `dir` may be replaced by `--force`: a directory (not a link) holding
/// only a run's files (foreign_run_entries empty) whose config.json is a run's, or holding nothing
/// but a lock or temporaries (a run killed before its config was written). The message lists what
/// is there.
void require_replaceable_run(const std::filesystem::path& dir, std::string_view what);

/// Removes the run files of `dir` (what foreign_run_entries does not list), keeping the lock file
/// that the caller holds; anything else found there is left in place.
void remove_run_files(const std::filesystem::path& dir);

/// Throws unless each of `files` in `dir` is absent or a regular file that an evaluation wrote:
/// metrics.json a JSON object with "policy" and "metrics", episodes.csv starting "seed,".
void require_replaceable_evaluation(const std::filesystem::path& dir, const std::vector<std::string>& files);

}  // namespace spa
