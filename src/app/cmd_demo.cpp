// rotowarp demo: the whole pipeline on the bundled assets alone. A driving clip is made from the
// astronaut with a known synthetic expression (animate/synthetic_drive.h: the jaw opening, a
// blink, the brows raised, a small turn), written as an H.264 video, tracked, and carried onto
// two targets, the astronaut herself and Chelsea the cat (eyes and nose only, so the other
// curves are left out for her); each gets an mp4 and a contact sheet.
#include <cstdio>
#include <filesystem>
#include <random>

#include "animate/animate_job.h"
#include "animate/synthetic_drive.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "gpu/context.h"
#include "image/image_io.h"
#include "io/output_path.h"
#include "io/user_error.h"
#include "video/video_writer.h"

namespace rw::app {

void add_demo_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Animate the bundled astronaut and cat with a driving clip made on the spot");
  static std::string dir = "demo";
  static int frames = 36;
  static bool quiet = false;
  cmd->add_option("-o,--output", dir, "Folder to write into (made if missing)")->capture_default_str();
  cmd->add_option("--frames", frames, "Frames of the driving clip")->capture_default_str()->check(CLI::Range(2, 10000));
  cmd->add_flag("-q,--quiet", quiet, "Print nothing on success");
  cmd->callback([] {
    namespace fs = std::filesystem;
    const std::string assets = ROTOWARP_ASSETS_DIR;
    const fs::path out(dir);
    make_output_folder(dir, "the demo's output");

    // One cycle of the expression over the clip: neutral, the mouth open and brows up, neutral.
    const Image face = load_image(assets + "/astronaut.png");
    SyntheticDrive drive;
    drive.period = frames;
    drive.jaw_px = 9;
    drive.brow_px = 4;
    drive.blink = 0.4;
    drive.noise = 1;
    const std::string driver = (out / "driver.mp4").string();
    {
      ProgressBar bar("driving clip", "frames", quiet);
      VideoWriter w = VideoWriter::open(driver, face.width, face.height, 24);
      std::mt19937 rng(1);
      for (int k = 0; k < frames; ++k) {
        w.write(k == 0 ? face : drive.frame(face, k, rng));
        bar.update(k + 1, frames);
      }
      w.close();
    }

    gpu::Context ctx;
    struct Target {
      const char* name;
      bool partial;  // a drawing with fewer curves than the driver's
    };
    for (const Target t : {Target{"astronaut", false}, Target{"cat", true}}) {
      AnimateJob job;
      job.video = driver;
      job.source_drawing = assets + "/astronaut.drawing.json";
      job.target = assets + "/" + t.name + ".png";
      job.target_drawing = assets + "/" + t.name + ".drawing.json";
      job.output = (out / (std::string(t.name) + ".mp4")).string();
      job.contact_sheet = (out / (std::string(t.name) + "_sheet.png")).string();
      job.ignore_unmatched = t.partial;
      // The driver's frame 0 is the astronaut as she is, on which her drawing was drawn: snapping
      // it again would only lose detail (the snake folds her 8 px tall left eye back on itself,
      // which the map to the cat's 55 px eyes magnifies sevenfold).
      job.snap_first = false;
      ProgressBar bar(t.name, "frames", quiet);
      const AnimateReport r = run_animate_job(ctx, job, [&](int done, int total) { bar.update(done, total); });
      bar.finish();
      if (!quiet)
        std::fprintf(stderr, "rotowarp demo: %s, %d frames of %dx%d in %.1f s -> %s, %s\n", t.name, r.rendered, r.width,
                     r.height, r.total_ms / 1000, job.output.c_str(), job.contact_sheet.c_str());
    }
    if (!quiet) std::fprintf(stderr, "rotowarp demo: the driving clip is %s\n", driver.c_str());
  });
}

}  // namespace rw::app
