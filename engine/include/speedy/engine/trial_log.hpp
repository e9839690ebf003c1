#pragma once
// DIR/trials.jsonl: one JSON object per finished trial, appended and flushed to disk (fsync) before
// the next is reported, so an interrupted batch loses at most the trials in flight.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace speedy::engine {

class TrialLog {
 public:
  // Opens `path` for appending (created if missing). A last line cut short by a crash is removed
  // first, so appending continues on a line boundary.
  explicit TrialLog(const std::filesystem::path& path);
  ~TrialLog();
  TrialLog(const TrialLog&) = delete;
  TrialLog& operator=(const TrialLog&) = delete;

  // Appends one record and makes it durable.
  void append(const nlohmann::json& record);

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
};

struct TrialLogContents {
  std::map<std::uint64_t, nlohmann::json> records;  // by trial index; a later duplicate wins
  std::size_t truncated_lines = 0;  // a cut-short last line (a crash mid-write), ignored
};

// Reads a trials.jsonl. A missing file reads as empty. A malformed line other than a cut-short last
// one, or a record without an "index", throws std::runtime_error naming file and line.
TrialLogContents readTrialLog(const std::filesystem::path& path);

// Which trial indices shard `shard` of `shard_count` runs: index % shard_count == shard.
std::vector<std::uint64_t> shardIndices(std::uint64_t trials, std::uint64_t shard,
                                        std::uint64_t shard_count);

struct ShardSpec {
  std::uint64_t shard = 0;
  std::uint64_t count = 1;
};
// Parses "K/N" with 0 <= K < N; throws std::invalid_argument naming the text otherwise.
ShardSpec parseShard(const std::string& text);

}  // namespace speedy::engine
