// rotowarp encode: a folder of numbered frames (what `animate -o DIR` writes, whole or in
// shards) into one H.264 video, in name order. It refuses a folder with a gap in its numbering,
// which is what a shard that has not finished leaves.
#include <cstdio>
#include <filesystem>
#include <set>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "io/output_path.h"
#include "io/user_error.h"
#include "video/frame_source.h"
#include "video/video_writer.h"

namespace rw::app {

namespace {

// The numbers of DIR's frames named NNNNNN.png, and the first missing between the lowest and the
// highest, or −1.
int first_gap(const std::string& dir, int& lowest, int& highest) {
  namespace fs = std::filesystem;
  std::set<int> numbers;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() != 10 || name.substr(6) != ".png" || name.find_first_not_of("0123456789") != 6) continue;
    numbers.insert(std::stoi(name.substr(0, 6)));
  }
  if (numbers.empty()) throw file_error(dir, "no frames named like 000000.png");
  lowest = *numbers.begin();
  highest = *numbers.rbegin();
  for (int k = lowest; k <= highest; ++k)
    if (!numbers.count(k)) return k;
  return -1;
}

}  // namespace

void add_encode_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("encode", "Encode a folder of numbered PNG frames (animate's output) as one H.264 video");
  static std::string dir, output;
  static double fps = 25;
  static bool quiet = false;
  cmd->add_option("--frames", dir, "Folder of frames (000000.png, 000001.png, ...)")->required();
  cmd->add_option("-o,--output", output, "Video to write (.mp4)")->required();
  cmd->add_option("--fps", fps, "Frames per second")->capture_default_str()->check(CLI::Range(0.001, 1000.0));
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    check_output_path(output, ".mp4", "the output video");
    if (!std::filesystem::is_directory(dir)) throw file_error(dir, "not a folder");
    int lowest = 0, highest = 0;
    const int gap = first_gap(dir, lowest, highest);
    if (gap >= 0)
      throw file_error(dir, "frame " + std::to_string(gap) + " is missing between " + std::to_string(lowest) + " and " +
                                std::to_string(highest) + " (a shard not finished?)");
    FrameSourceOptions opt;
    opt.sequence_fps = fps;
    FrameSource frames = FrameSource::open(dir, {}, opt);
    VideoWriter video = VideoWriter::open(output, frames.width(), frames.height(), fps);
    ProgressBar bar("encoding", "frames", quiet);
    Frame f;
    const int total = highest - lowest + 1;
    while (frames.next(f)) {
      video.write(f.image);
      bar.update(video.frames_written(), total);
    }
    video.close();
    bar.finish();
    if (!quiet)
      std::fprintf(stderr, "rotowarp encode: %d frames of %dx%d at %.3g fps (%s) -> %s\n", video.frames_written(),
                   video.width(), video.height(), fps, video.codec_name().c_str(), output.c_str());
  });
}

}  // namespace rw::app
