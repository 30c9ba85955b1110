// Shards of one `synmov dataset`: how the work (cameras x frames) is split, where a shard keeps
// the parts of the accumulated files it owns, and the merge that joins them into the files one
// process writes (docs/scale-out.md). The one-process run is itself shard 0 of 1 followed by the
// merge, so both paths share this code and cannot drift.
//
// Layout under the dataset folder <out>:
//   <out>/.shards/<I>-of-<N>/shard.json       the shard's command line, options, item range;
//                                             written before any of its output
//   <out>/.shards/<I>-of-<N>/items/NNNNNN-KKK.json
//                                             one per finished image (dataset frame NNNNNN,
//                                             camera index KKK): its annotation parts and the
//                                             SHA-256 of every file it wrote; written after them
//   <out>/.shards/<I>-of-<N>/people.json      people.csv rows and ids.json records of the
//                                             frames whose people the shard owns
//   <out>/.shards/<I>-of-<N>/statics.json     hashes of the files written once (owner of item 0)
//   <out>/.shards/<I>-of-<N>/manifest.sha256  every file above and every final file the shard
//                                             wrote, paths relative to <out>; written last, so
//                                             its presence says the shard finished
// Images go straight to their final names. Every file is written whole (temporary + rename).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace synmov::apps {

/// The folder under <out> that holds every shard's parts; the merge removes it.
inline constexpr const char* kShardsFolder = ".shards";

/// Shard `index` of `count` (--shard I/N: 0 <= I < N).
struct ShardId {
  int index = 0;
  int count = 1;
};

/// Parses "I/N" (0 <= I < N <= kMaxShards). Throws UsageError naming --shard.
ShardId parse_shard(const std::string& text);
inline constexpr int kMaxShards = 1000000;

/// "<I>-of-<N>", the shard's folder name under kShardsFolder.
std::string shard_folder_name(ShardId s);

/// The split rule. The work is `frames` x `cameras` items, numbered frame-major: item
/// i = (frame first + i / cameras, camera i % cameras), the order in which one process renders
/// them. Shard I of N owns items [floor(I T / N), floor((I + 1) T / N)) of the T items: contiguous
/// (each shard simulates the crowd only up to its own last frame), sizes differing by at most one,
/// a pure function of (T, I, N). Shards beyond T items own none (and still finish).
struct WorkSplit {
  int first = 0;    ///< synmov frame of dataset frame 1
  int frames = 0;   ///< dataset length
  int cameras = 0;  ///< >= 1
  long long total() const { return (long long)frames * cameras; }
  long long begin(ShardId s) const { return total() * s.index / s.count; }
  long long end(ShardId s) const { return total() * (s.index + 1) / s.count; }
  int frame_of(long long item) const { return first + int(item / cameras); }
  int camera_of(long long item) const { return int(item % cameras); }
  /// The frames whose people (people.csv rows, ids.json records) shard `s` owns: those whose
  /// camera-0 item it owns, and the frames before `first` for the owner of item 0. [from, to).
  int people_from(ShardId s) const;
  int people_to(ShardId s) const;
  /// True for the shard that owns item 0: it writes the files written once (objects.json,
  /// calibrations, CDnet's ROI, temporal ROI and background, MOT's seqinfo.ini).
  bool owns_statics(ShardId s) const { return begin(s) == 0 && end(s) > 0; }
};

/// The command that (re)runs shard `s` as recorded in a shard.json: `cd CWD && PROGRAM dataset
/// ARGS... --shard I/N`, each word quoted for a POSIX shell where it needs it.
std::string shard_command(const std::string& cwd, const std::string& program,
                          const std::vector<std::string>& args, ShardId s);

/// Words quoted for a POSIX shell where needed (single quotes).
std::string shell_quote(const std::string& word);

/// What the merge reports.
struct MergeResult {
  int shards = 0;
  std::size_t files = 0;  ///< files in the final manifest written by this merge
};

/// Joins the shards under <out>/.shards into the dataset's accumulated files (ids.json,
/// people.csv, per camera foot_points.csv, mot/gt/gt.txt, gt_amodal.txt, coco/instances.json)
/// and manifest.sha256, after checking every file each shard lists against its hash; then
/// removes .shards. Throws Error naming each missing, unfinished or damaged shard with the
/// command that redoes it; nothing is written then.
MergeResult merge_dataset_shards(const std::filesystem::path& out);

/// `synmov dataset merge DIR [--quiet]`.
int run_dataset_merge_command(int argc, char** argv);
void parse_dataset_merge_options(int argc, char** argv);

}  // namespace synmov::apps
