// rotowarp preview: the live preview and drawing editor (GLFW window, Vulkan swapchain on the
// compute Context, Dear ImGui panels). Three panes: the driver's curves, the target with its
// curves, the animated result, which goes from the warp kernel's buffer to the screen without a
// trip through host memory. A timeline plays, pauses and scrubs the motion; dragging a target
// point with the mouse re-solves and re-warps the frame under the cursor. Headless for tests:
// --script plays UI actions (edit/ui_script.h), --screenshot writes the presented image and
// exits, --stats prints the frame rate.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <deque>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "animate/contact_sheet.h"
#include "animate/frame_renderer.h"
#include "app/commands.h"
#include "app/preview/playback_cache.h"
#include "app/preview/preview_window.h"
#include "app/preview/x11_request_length.h"
#include "drawing/drawing_io.h"
#include "drawing/smooth_curve.h"
#include "edit/drawing_editor.h"
#include "edit/ui_script.h"
#include "image/draw.h"
#include "image/image_io.h"
#include "retarget/reference_frame.h"
#include "track/track_job.h"
#include "track/keyframe_tracking.h"
#include "track/track_overlay.h"
#include "track/tracker.h"
#include "video/frame_source.h"
#include "snap/edge_image.h"
#include "snap/snap_job.h"
#include "io/elapsed.h"
#include "io/user_error.h"

namespace rw::app {

namespace {

constexpr int kGap = 8, kTop = 28;  // below the menu bar
// Below the panes: the drawing panel on the left, the timeline beside it at the bottom.
constexpr int kPanelWidth = 620, kPanelHeight = 200, kTimelineHeight = 112;

// What the preview holds: the motion (the driver's curves, frame by frame), the target and the
// two drawings being edited, and the renderer made from them.
struct PreviewState {
  Motion motion;
  std::string motion_path = "the motion";
  Image target;
  std::string target_path;
  DrawingEditor source, target_drawing;
  std::string target_drawing_path = "the target drawing";
  int frame = 0;
  bool playing = false;
  std::unique_ptr<FrameRenderer> renderer;
  uint64_t rendered_revision = ~0ull;
  // With --video: its frames, and what the tracker knew of each point (an edit of a driver
  // frame makes it a keyframe and re-tracks the frames on both sides up to the next keyframes).
  std::vector<Image> frames;
  std::vector<TrackedFrame> tracked;
  std::set<int> keyframes;     // frame 0 and every driver frame edited: tracking passes through them
  Drawing source0;             // the driver's frame 0 as snapped, with its flags and corners
  int source_frame = -1;       // the frame whose curves the source editor holds
  uint64_t source_committed = 0;
  std::string status;  // the last problem, shown in the window
  int generation = 0;  // counts loads and renderers: what was made before is stale
  PoseTransfer pose;   // what of the driver's head motion reaches the target (--pose), as `animate`
  DrawingSolve solve{.pin_border = true};  // --grid, --beta, --spacing, --tolerance, as `animate`

  bool ready() const { return !motion.frames.empty() && target.width > 0 && !target_drawing.drawing().curves.empty(); }
};

// What a driver frame's curves give the target (as `animate`): with --pose still (the default),
// the expression alone, the head's pose taken out against the first frame and the reference;
// with --pose follow, also the head's pose from the reference's, carried onto the target's head.
struct Transferred {
  std::vector<Curve> curves;
  HeadMove head;
};
Transferred transferred(const PreviewState& s, const std::vector<Curve>& curves) {
  const std::vector<Curve>& first = s.motion.frames.front().curves;
  if (!removes_pose(first, s.pose)) return {curves, {}};
  // --reference auto: found again against the target drawing as it is now (it may be edited).
  const int reference = s.pose.auto_reference ? reference_like_target(s.motion, s.target_drawing.drawing()) : s.pose.reference;
  const auto ref = std::find_if(s.motion.frames.begin(), s.motion.frames.end(),
                                [&](const MotionFrame& f) { return f.index == reference; });
  const std::vector<Curve>& at_reference = ref == s.motion.frames.end() ? first : ref->curves;
  const std::vector<RigidPoint> rigid = rigid_points(first, s.pose.head.rigid);
  const Affine2 now = fit_head_pose(first, curves, rigid, s.pose.head).pose;
  const Affine2 then = fit_head_pose(first, at_reference, rigid, s.pose.head).pose;
  Transferred t{expression_curves(first, curves, at_reference, now, then), {}};
  if (s.pose.mode == PoseMode::Follow && s.renderer)
    t.head = carry_pose(head_carry(first, rigid, s.renderer->map()), now, then, s.pose.follow);
  return t;
}

// The driver's frame 0 as a drawing: the motion's curves, the target's flags.
Drawing driver0(const PreviewState& s) {
  return motion_frame_drawing(s.motion, s.motion.frames.front(), s.target_drawing.drawing());
}

// (Re)makes the renderer when what it is made from changed.
// `bgra`: the window's byte order (PreviewWindow::bgra), which the result is warped in.
void update_renderer(const gpu::Context& ctx, PreviewState& s, bool bgra) {
  if (!s.ready()) return;
  if (s.renderer && s.rendered_revision == s.target_drawing.revision()) return;
  const Drawing& t = s.target_drawing.drawing();
  if (s.renderer) {
    s.renderer->set_target_drawing(t);
  } else {
    RenderSettings settings;
    settings.cross.ignore_unmatched = true;
    settings.solve = s.solve;
    settings.bgra = bgra;
    s.renderer = std::make_unique<FrameRenderer>(ctx, driver0(s), s.motion_path, s.target, t, s.target_drawing_path,
                                                 s.target.width, s.target.height, settings);
    ++s.generation;
  }
  s.rendered_revision = s.target_drawing.revision();
}

Image with_curves(const Image& base, const std::vector<Curve>& curves, Rgba8 colour, const Selection* sel) {
  Image out = base;
  for (size_t c = 0; c < curves.size(); ++c) {
    const Curve& k = curves[c];
    const bool selected = sel && sel->curve == int(c);
    // Tears in red, where the plate is cut; the selected curve drawn thicker.
    const Rgba8 line = k.tear ? Rgba8{255, 60, 60, 255} : colour;
    if (k.points.size() == 1)
      draw_marker(out, k.points[0], line, 3);
    else
      draw_polyline(out, curve_as_drawn(k), k.closed, line, selected ? 2.2 : 1.2);
    for (size_t i = 0; i < k.points.size(); ++i) {
      const bool picked = sel && sel->curve == int(c) && sel->point == int(i);
      draw_marker(out, k.points[i], picked ? Rgba8{255, 255, 255, 255} : colour, picked ? 5 : 2.5);
    }
  }
  return out;
}


struct Layout {
  int driver_x = kGap, target_x = 0, result_x = 0, y = kTop;
};

Layout layout_of(const PreviewState& s) {
  Layout l;
  l.target_x = l.driver_x + (s.motion.width > 0 ? s.motion.width : 0) + kGap;
  l.result_x = l.target_x + s.target.width + kGap;
  return l;
}

// The window that holds the panes 1:1 and the panels below them, and no more: on lavapipe every
// presented pixel goes to the X server through a socket (in PutImages of 256 KiB,
// x11_request_length.cpp), about 1.5 ms of Xvfb's CPU a megapixel, and is composed first.
std::pair<int, int> fitted_window(const PreviewState& s) {
  if (s.motion.width <= 0 && s.target.width <= 0) return {1280, 720};
  const Layout l = layout_of(s);
  const int w = std::max(kPanelWidth + 3 * kGap + 480, l.result_x + s.target.width + kGap);
  const int h = kTop + std::max(s.motion.height, s.target.height) + kGap + kPanelHeight + kGap;
  return {w, h};
}

void load(PreviewState& s, UiFile what, const std::string& path) {
  ++s.generation;
  switch (what) {
    case UiFile::motion:
      s.motion = read_motion(path);
      s.motion_path = path;
      s.frames.clear();  // a stored motion has no frames to track again from
      s.tracked.clear();
      s.frame = 0;
      s.renderer.reset();
      break;
    case UiFile::target_image:
      s.target = load_image(path);
      s.target_path = path;
      s.renderer.reset();
      break;
    case UiFile::target_drawing:
      s.target_drawing.load(path);
      s.target_drawing_path = path;
      break;
    case UiFile::source_drawing:
      s.source.load(path);
      break;
    case UiFile::video:
      throw UserError(path + ": a video needs the drawing of its first frame: pass --video and --source-drawing");
  }
}

// The preview keeps the driver's frames to show them and to track again from any of them.
constexpr int kMaxVideoFrames = 3000;

// The curves of a motion frame as a drawing of the driver, with frame 0's flags and corners.
Drawing driver_drawing(const PreviewState& s, const std::vector<Curve>& curves) {
  Drawing d{s.motion.width, s.motion.height, curves};
  for (size_t c = 0; c < d.curves.size() && c < s.source0.curves.size(); ++c) {
    d.curves[c].closed = s.source0.curves[c].closed;
    d.curves[c].tear = s.source0.curves[c].tear;
    d.curves[c].corners = s.source0.curves[c].corners;
  }
  return d;
}

// Frame k becomes a keyframe (its curves as they are now) and the frames from the keyframe before
// it to the one after it are tracked again, blended from both sides as `rotowarp track
// --keyframe` does (track/keyframe_tracking.h): an edit reaches back and forth up to the
// neighbouring keyframes.
void retrack_around(const gpu::Context& ctx, PreviewState& s, int k) {
  TrackOptions opt;
  opt.sigma = snap_sigma(s.frames[size_t(k)], SnapOptions{});
  s.keyframes.insert(k);
  // Every keyframe's drawing: the passes look for points with their appearance too.
  std::map<int, Drawing> drawings;
  std::vector<KeyframeRef> all;
  for (int f : s.keyframes) all.push_back({f, &(drawings[f] = driver_drawing(s, s.motion.frames[size_t(f)].curves))});
  const Drawing& here = drawings.at(k);
  // With the tracker's confidence, as `track` writes it: a motion saved here keeps it.
  const bool confidence = opt.method == TrackMethod::Region;
  s.tracked[size_t(k)] = keyframe_frame(here.curves);
  s.motion.frames[size_t(k)] = motion_frame(s.tracked[size_t(k)], s.motion.frames[size_t(k)].index, confidence);
  auto store = [&](int a, const std::vector<TrackedFrame>& between) {
    for (size_t j = 0; j < between.size(); ++j) {
      const size_t f = size_t(a) + 1 + j;
      s.tracked[f] = between[j];
      s.motion.frames[f] = motion_frame(between[j], s.motion.frames[f].index, confidence);
    }
  };
  const auto after = s.keyframes.upper_bound(k);
  if (k > 0) {
    const int a = *std::prev(s.keyframes.lower_bound(k));
    store(a, track_between(s.frames, a, drawings.at(a), k, &here, opt, &ctx, {}, all));
  }
  if (after == s.keyframes.end())
    store(k, track_between(s.frames, k, here, int(s.frames.size()), nullptr, opt, &ctx, {}, all));
  else
    store(k, track_between(s.frames, k, here, *after, &drawings.at(*after), opt, &ctx, {}, all));
  // Damaged frames mended as `track` mends them.
  for (int f : mend_outliers(s.tracked))
    s.motion.frames[size_t(f)] = motion_frame(s.tracked[size_t(f)], s.motion.frames[size_t(f)].index, confidence);
}

void track_video(const gpu::Context& ctx, PreviewState& s, const std::string& video, const std::string& drawing) {
  const Drawing rough = read_drawing(drawing);
  FrameSource src = FrameSource::open(video);
  Frame f;
  s.frames.clear();
  while (src.next(f)) {
    if (int(s.frames.size()) == kMaxVideoFrames)
      throw file_error(video, "over " + std::to_string(kMaxVideoFrames) + " frames, more than the preview keeps; track it with `rotowarp track` and pass --motion");
    s.frames.push_back(f.image);
  }
  check_drawing_on_frames(rough, drawing, s.frames.front(), video);
  TrackOptions opt;
  s.source0 = first_frame_drawing(rough, s.frames.front(), true, opt);
  s.motion = Motion{s.source0.width, s.source0.height, src.fps(), {}};
  for (size_t k = 0; k < s.frames.size(); ++k) {
    MotionFrame m{int(k), {}};
    if (k == 0)
      for (const Curve& c : s.source0.curves) m.curves.push_back(Curve{c.name, false, false, c.points, {}});
    s.motion.frames.push_back(std::move(m));
  }
  s.tracked.assign(s.frames.size(), TrackedFrame{});
  s.keyframes.clear();
  s.motion_path = video;
  retrack_around(ctx, s, 0);
  ++s.generation;
}

// The source editor holds the shown frame's curves; an edit made there (a drag ended, a script
// action) becomes that frame's curves and the frames after it are tracked again.
void sync_source(const gpu::Context& ctx, PreviewState& s, bool dragging) {
  if (s.frames.empty() || s.motion.frames.empty()) return;
  if (s.source_frame == s.frame && s.source.revision() != s.source_committed && !dragging) {
    MotionFrame& m = s.motion.frames[size_t(s.frame)];
    const Drawing& d = s.source.drawing();
    if (d.curves.size() != m.curves.size()) throw UserError("preview: a driver frame's curves can be moved, not added or removed");
    for (size_t c = 0; c < m.curves.size(); ++c) {
      if (d.curves[c].points.size() != m.curves[c].points.size())
        throw UserError("preview: a driver frame keeps its curves' point counts (" + m.curves[c].name + ")");
      m.curves[c].points = d.curves[c].points;
    }
    retrack_around(ctx, s, s.frame);
    if (s.frame == 0) s.renderer.reset();  // frame 0 is what the map is fitted on
    ++s.generation;
    s.source_committed = s.source.revision();
  }
  if (s.source_frame != s.frame && !dragging) {
    s.source = DrawingEditor(driver_drawing(s, s.motion.frames[size_t(s.frame)].curves));
    s.source_frame = s.frame;
    s.source_committed = s.source.revision();
  }
}

// Files dropped on the window, loaded between frames by their extension.
std::vector<std::string> dropped_files;

void on_drop(GLFWwindow*, int count, const char** paths) {
  for (int i = 0; i < count; ++i) dropped_files.emplace_back(paths[i]);
}

void load_dropped(PreviewState& s, const std::string& path) {
  const auto ends = [&](const char* e) {
    const std::string x(e);
    return path.size() >= x.size() && path.compare(path.size() - x.size(), x.size(), x) == 0;
  };
  if (ends(".motion.json"))
    load(s, UiFile::motion, path);
  else if (ends(".drawing.json"))
    load(s, UiFile::target_drawing, path);
  else if (ends(".png") || ends(".PNG") || ends(".jpg") || ends(".jpeg") || ends(".JPG"))
    load(s, UiFile::target_image, path);
  else
    throw UserError(path + ": drop a .motion.json, a .drawing.json or a PNG/JPEG image");
}

// The File menu: load or save by path (a file dialog is not in ImGui; dropping files on the
// window loads them too).
void file_menu(PreviewState& s) {
  static char path[512] = "";
  static int kind = -1;  // what the popup loads or saves
  static const char* const kinds[] = {"Load motion", "Load target image", "Load target drawing", "Save target drawing",
                                      "Save motion"};
  if (ImGui::BeginMainMenuBar()) {
    if (ImGui::BeginMenu("File")) {
      for (int k = 0; k < 5; ++k)
        if (ImGui::MenuItem(kinds[k])) kind = k;
      ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
  }
  if (kind >= 0) {
    ImGui::OpenPopup("file");
    if (ImGui::BeginPopupModal("file", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::TextUnformatted(kinds[kind]);
      ImGui::InputText("path", path, sizeof path);
      if (ImGui::Button("OK")) {
        try {
          if (kind == 0) load(s, UiFile::motion, path);
          if (kind == 1) load(s, UiFile::target_image, path);
          if (kind == 2) load(s, UiFile::target_drawing, path);
          if (kind == 3) s.target_drawing.save(path);
          if (kind == 4) write_motion(path, s.motion);
          s.status.clear();
        } catch (const UserError& e) {
          s.status = e.what();
        }
        kind = -1;
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) {
        kind = -1;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
}

// The drawing panel: the target's curves, and what the mouse cannot do alone.
void drawing_panel(PreviewState& s, const EdgeImage* edges, bool& show_field) {
  DrawingEditor& e = s.target_drawing;
  static char name[64] = "new_curve";
  static char save_path[512] = "";
  static bool closed = false, tear = false;
  if (!save_path[0] && !s.target_drawing_path.empty())
    std::snprintf(save_path, sizeof save_path, "%s", s.target_drawing_path.c_str());
  ImGui::Begin("Target drawing");
  const Drawing& d = e.drawing();
  for (size_t c = 0; c < d.curves.size(); ++c) {
    const Curve& k = d.curves[c];
    const std::string label = k.name + (k.closed ? "  (closed)" : "") + (k.tear ? "  (tear)" : "") + "##" + std::to_string(c);
    if (ImGui::Selectable(label.c_str(), e.selection().curve == int(c))) e.select(int(c));
  }
  ImGui::Separator();
  ImGui::InputText("name", name, sizeof name);
  ImGui::Checkbox("closed", &closed);
  ImGui::SameLine();
  ImGui::Checkbox("tear", &tear);
  if (ImGui::Button("Add curve")) e.select(e.add_curve(name, closed, tear));
  const int sel = e.selection().curve;
  if (sel >= 0 && sel < int(d.curves.size())) {
    ImGui::SameLine();
    if (ImGui::Button("Rename")) e.rename_curve(sel, name);
    ImGui::SameLine();
    if (ImGui::Button("Delete curve")) e.delete_curve(sel);
  }
  if (e.selection().curve >= 0 && e.selection().point >= 0 && ImGui::Button("Delete point"))
    e.delete_point(e.selection().curve, e.selection().point);
  if (edges && e.selection().curve >= 0 && ImGui::Button("Snap curve")) e.snap(e.selection().curve, *edges);
  ImGui::TextUnformatted("click: pick a point, drag: move it; shift+click: add to the selected curve");
  ImGui::InputText("file", save_path, sizeof save_path);
  if (ImGui::Button("Save drawing")) e.save(save_path);
  ImGui::Checkbox("field overlay", &show_field);
  ImGui::End();
}

}  // namespace

void add_preview_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("preview", "Live preview and drawing editor in a window (GLFW, Vulkan, ImGui)");
  static std::string motion, video, source_drawing, target, target_drawing, script, screenshot;
  static bool stats = false;
  static int width = 0, height = 0;
  cmd->add_option("--motion", motion, "A tracked motion (*.motion.json)");
  cmd->add_option("--video", video, "A driving video, tracked first with --source-drawing");
  cmd->add_option("--source-drawing", source_drawing, "Drawing of the driver's first frame");
  cmd->add_option("--target", target, "Image to animate");
  cmd->add_option("--target-drawing", target_drawing, "Drawing of the target");
  cmd->add_option("--script", script, "Play these UI actions (see src/edit/ui_script.h), then exit");
  cmd->add_option("--screenshot", screenshot, "Write the presented image (PNG) once the script has run, then exit");
  cmd->add_flag("--stats", stats,
                "Print the frame rate while playing as N fps (frames that loaded files left out), the time of "
                "each stage and where the result pane is, on exit");
  static PoseTransfer pose;
  static std::string pose_mode = "still";
  add_pose_options(cmd, pose, pose_mode);
  static DrawingSolve solve{.pin_border = true};
  add_solve_options(cmd, solve);
  cmd->add_option("--width", width, "Window width (default: fitted to the panes)");
  cmd->add_option("--height", height, "Window height (default: fitted to the panes)");
  cmd->callback([] {
    const std::vector<UiAction> actions = script.empty() ? std::vector<UiAction>{} : read_ui_script(script);
    // Made in this order and destroyed in the reverse: the native window, the Context with its
    // surface, the swapchain and ImGui, then what renders on them.
    if (width < 0 || height < 0 || width > 16384 || height > 16384)
      throw UserError("--width and --height must be between 1 and 16384 (or left out: fitted to the panes)");
    const GlfwWindow native(width > 0 ? width : 1280, height > 0 ? height : 720, "rotowarp preview");
    const gpu::Context ctx(native.context_options());
    PreviewWindow window(native, ctx);
    glfwSetDropCallback(native.handle(), on_drop);
    PreviewState s;
    apply_pose_mode(pose_mode, pose);
    s.pose = pose;
    solve.check();
    s.solve = solve;
    std::optional<EdgeImage> target_edges;  // for snapping, made on first need
    int edges_generation = -1;
    bool show_field = false;
    if (!video.empty()) {
      if (source_drawing.empty()) throw UserError("--video needs --source-drawing (the drawing of its first frame)");
      if (!motion.empty()) throw UserError("--video and --motion are one or the other");
    }
    if (!motion.empty()) load(s, UiFile::motion, motion);
    if (!video.empty()) track_video(ctx, s, video, source_drawing);
    else if (!source_drawing.empty()) load(s, UiFile::source_drawing, source_drawing);
    if (!target.empty()) load(s, UiFile::target_image, target);
    if (!target_drawing.empty()) load(s, UiFile::target_drawing, target_drawing);
    if (width == 0 || height == 0) {
      const auto [w, h] = fitted_window(s);
      glfwSetWindowSize(native.handle(), width > 0 ? width : w, height > 0 ? height : h);
    }

    size_t next_action = 0;
    int frames_left = 0;  // of a scripted `play`
    bool exit_after = !screenshot.empty() || !script.empty();
    double play_seconds = 0, recent_ms = 0;
    std::deque<double> recent_frames;  // ms of the last played frames, for the rate in the window
    int play_frames = 0;
    std::optional<PointHit> dragging, source_dragging;
    Image shot;
    // What the result pane shows, and what it was made from: an unchanged frame at rest is not
    // solved again.
    struct Key {
      int generation, frame;
      uint64_t revision;
      bool interactive;
      bool operator==(const Key&) const = default;
    };
    const gpu::Buffer* result = nullptr;
    Key result_key{-1, -1, 0, false};
    const gpu::Buffer* target_pane = nullptr;
    uint64_t target_pane_revision = 0;
    int target_pane_generation = -1;
    Selection target_pane_selection;
    int shot_frame = -1, shown_frames = 0;
    double frame_ms_total = 0, host_ms_total = 0, present_ms_total = 0;
    Image driver_base;
    // The frame rate counts the time from one presented frame to the next: events, script
    // actions and the work done ahead for the next frame included.
    auto frame_start = Clock::now();
    // Whether the frame about to be shown is a screenshot's (a script's `screenshot` next, or
    // --screenshot's after the last action), and whether it is solved interactively: asked
    // both for the frame now and for the next one warped ahead, so the two agree.
    const auto script_shot = [&] {
      return next_action < actions.size() && actions[next_action].kind == UiActionKind::screenshot;
    };
    const auto final_shot = [&] { return !screenshot.empty() && frames_left <= 1 && next_action >= actions.size(); };
    // Interactive (FrameRenderer: warm-started from the frame before) only while a point is
    // dragged: played frames come from the playback cache, rendered as `animate` renders them.
    const auto interactive_frame = [&] { return dragging.has_value() && !script_shot() && !final_shot(); };
    PlaybackCache played;
    int rendered_for_play = 0;  // frames the cache was filled with (--stats)
    double fill_ms = 0;
    for (;;) {
      window.poll();
      if (window.should_close()) break;
      for (const std::string& f : dropped_files) {
        try {
          load_dropped(s, f);
        } catch (const UserError& e) {
          s.status = e.what();
        }
      }
      dropped_files.clear();
      // Script actions run between frames: edits at once, `play N` over the next N frames.
      while (frames_left == 0 && next_action < actions.size()) {
        sync_source(ctx, s, false);
        const UiAction& a = actions[next_action++];
        if (is_drawing_edit(a)) {
          apply_edit(a, s.source, s.target_drawing);
        } else if (a.kind == UiActionKind::load) {
          load(s, a.what, a.path);
        } else if (a.kind == UiActionKind::play) {
          frames_left = a.count;
          break;
        } else if (a.kind == UiActionKind::frame) {
          s.frame = a.count;
        } else if (a.kind == UiActionKind::resize) {
          glfwSetWindowSize(native.handle(), a.count, a.point);
        } else if (a.kind == UiActionKind::screenshot) {
          --next_action;  // taken after the next frame is shown
          break;
        } else if (a.kind == UiActionKind::save) {
          if (a.what != UiFile::motion) throw UserError(a.where() + ": unexpected save");
          write_motion(a.path, s.motion);
        }
      }
      try {
        sync_source(ctx, s, source_dragging.has_value());
      } catch (const UserError& e) {
        s.status = e.what();
      }
      if (!window.begin_frame()) continue;
      const auto t0 = Clock::now();
      const Layout l = layout_of(s);
      const int showing = s.frame;
      const int generation = s.generation;
      try {
        update_renderer(ctx, s, window.bgra());
      } catch (const UserError& e) {
        s.status = e.what();
        s.renderer.reset();
        ++s.generation;
      }
      // A screenshot shows the frame as `animate` renders it; so does a frame at rest. While it
      // plays or a point is dragged, frames are solved on the coarser interactive grid,
      // warm-started (FrameRenderer).
      const bool take = script_shot();
      const bool last_shot = final_shot();
      const bool moving = interactive_frame();
      const bool play_now = (s.playing || frames_left > 0) && !dragging;
      // Before a frame is played the frames to play are rendered and kept, one a window frame so
      // that the window stays live: the whole clip for Play, the next N for a script's `play N`.
      bool filling = false;
      if (!s.motion.frames.empty()) {
        s.frame = std::clamp(s.frame, 0, int(s.motion.frames.size()) - 1);
        const std::vector<Curve>& driver = s.motion.frames[size_t(s.frame)].curves;
        if (driver_base.width != s.motion.width || driver_base.height != s.motion.height)
          driver_base = Image::gray(s.motion.width, s.motion.height, 60);
        const auto th = Clock::now();
        if (!s.frames.empty()) {
          // The video frame, its points coloured by where the tracker got them (track_overlay).
          TrackedFrame shown = s.tracked[size_t(s.frame)];
          shown.curves = s.source.drawing().curves;
          window.picture(window.upload(0, track_overlay(s.frames[size_t(s.frame)], shown, TrackOptions{}.min_confidence)),
                         s.motion.width, s.motion.height, l.driver_x, l.y);
        } else if (!s.motion.frames[size_t(s.frame)].confidence.empty()) {
          // A tracked motion: its points coloured by the tracker's confidence, red to green.
          const MotionFrame& m = s.motion.frames[size_t(s.frame)];
          TrackedFrame shown;
          shown.curves = driver_drawing(s, m.curves).curves;
          for (size_t c = 0; c < m.curves.size(); ++c) {
            const size_t n = m.curves[c].points.size();
            shown.confidence.push_back(c < m.confidence.size() && m.confidence[c].size() == n ? m.confidence[c]
                                                                                              : std::vector<double>(n, 1.0));
            shown.source.emplace_back(n, PointSource::Keyframe);
          }
          window.picture(window.upload(0, track_overlay(driver_base, shown, 0.0)), s.motion.width, s.motion.height,
                         l.driver_x, l.y);
        } else {
          window.picture(window.upload(0, with_curves(driver_base, driver, Rgba8{80, 255, 120, 255}, nullptr)),
                         s.motion.width, s.motion.height, l.driver_x, l.y);
        }
        host_ms_total += ms_since(th);
        if (s.renderer) {
          played.made_from(s.generation, s.target_drawing.revision());
          const int frames = int(s.motion.frames.size());
          const size_t frame_bytes = size_t(s.target.width) * s.target.height * 4;
          // Frame k as `animate` renders it, in the window's byte order.
          const auto rendered = [&](int k) {
            Image out = Image::blank(s.target.width, s.target.height);
            const Transferred t = transferred(s, s.motion.frames[size_t(k)].curves);
            s.renderer->render(s.renderer->frame_target(t.curves), out, t.head);
            return out;
          };
          const int missing =
              play_now ? played.first_missing(s.frame, frames_left > 0 ? frames_left : frames, frames, frame_bytes) : -1;
          if (missing >= 0) {
            const auto tf = Clock::now();
            played.keep(missing, rendered(missing));
            fill_ms += ms_since(tf);
            ++rendered_for_play;
            filling = true;
            s.status = "rendering the frames to play: " + std::to_string(played.size()) + " of " +
                       std::to_string(std::min(frames_left > 0 ? frames_left : frames, frames));
          } else if (play_now && s.status.rfind("rendering the frames to play", 0) == 0) {
            s.status.clear();
          }
          // Filling starts at the frame shown, so that one is kept from the first fill on.
          const Image* kept = play_now ? played.find(s.frame) : nullptr;
          if (play_now && !kept) {
            // Past the cache's budget: rendered as played.
            window.picture(window.upload_as_is(2, rendered(s.frame)), s.target.width, s.target.height, l.result_x, l.y);
            result_key = Key{-1, -1, 0, false};
          } else if (kept) {
            window.picture(window.upload_as_is(2, *kept), s.target.width, s.target.height, l.result_x, l.y);
            result_key = Key{-1, -1, 0, false};
          } else {
            const Key key{s.generation, s.frame, s.target_drawing.revision(), moving};
            if (key != result_key) {
              const Transferred t = transferred(s, driver);
              result = &s.renderer->render_on_device(s.renderer->frame_target(t.curves), moving, t.head);
              result_key = key;
            }
            window.picture(*result, s.target.width, s.target.height, l.result_x, l.y);
          }
        }
      }
      if (s.target.width > 0) {
        // Drawn again only when the drawing or its selection changed.
        const Selection sel = s.target_drawing.selection();
        if (target_pane_generation != s.generation || target_pane_revision != s.target_drawing.revision() ||
            !(target_pane_selection == sel)) {
          target_pane = &window.upload(1, with_curves(s.target, s.target_drawing.drawing().curves,
                                                      Rgba8{255, 170, 40, 255}, &sel));
          target_pane_revision = s.target_drawing.revision();
          target_pane_generation = s.generation;
          target_pane_selection = sel;
        }
        window.picture(*target_pane, s.target.width, s.target.height, l.target_x, l.y);
      }
      // Dragging a target point with the mouse: the nearest point within 6 px, moved with the
      // cursor; the next frame re-solves with it (the renderer follows the editor's revision).
      ImGuiIO& io = ImGui::GetIO();
      const glm::dvec2 m(io.MousePos.x - l.target_x, io.MousePos.y - l.y);
      // The same on the driver pane, for a video: the edit re-tracks the frames after this one
      // once the drag ends (sync_source).
      const glm::dvec2 md(io.MousePos.x - l.driver_x, io.MousePos.y - l.y);
      if (!io.WantCaptureMouse && !s.frames.empty() && md.x >= 0 && md.y >= 0 && md.x < s.motion.width &&
          md.y < s.motion.height) {
        if (ImGui::IsMouseClicked(0)) {
          source_dragging = s.source.nearest_point(md, 6.0);
          if (source_dragging) s.source.begin_drag();
        } else if (source_dragging && ImGui::IsMouseDown(0)) {
          s.source.move_point(source_dragging->curve, source_dragging->point, md);
        }
      }
      if (source_dragging && !ImGui::IsMouseDown(0)) {
        s.source.end_drag();
        source_dragging.reset();
      }
      if (!io.WantCaptureMouse && s.target.width > 0) {
        const bool inside = m.x >= 0 && m.y >= 0 && m.x < s.target.width && m.y < s.target.height;
        if (ImGui::IsMouseClicked(0) && io.KeyShift && inside && s.target_drawing.selection().curve >= 0) {
          const int c = s.target_drawing.selection().curve;
          s.target_drawing.select(c, s.target_drawing.add_point(c, m));
        } else if (ImGui::IsMouseClicked(0) && inside) {
          dragging = s.target_drawing.nearest_point(m, 6.0);
          if (dragging) {
            s.target_drawing.select(dragging->curve, dragging->point);
            s.target_drawing.begin_drag();
          }
        } else if (dragging && ImGui::IsMouseDown(0)) {
          s.target_drawing.move_point(dragging->curve, dragging->point, m);
        } else if (dragging && !ImGui::IsMouseDown(0)) {
          s.target_drawing.end_drag();
          dragging.reset();
        }
      }

      if (s.target.width > 0) {
        if (edges_generation != s.generation) {
          target_edges.emplace(edge_image(s.target, snap_sigma(s.target, SnapOptions{})));
          edges_generation = s.generation;
        }
        // Below the panes, so that it never covers the result.
        const int below = kTop + std::max(s.motion.height, s.target.height) + kGap;
        ImGui::SetNextWindowPos(ImVec2(float(kGap), float(below)), ImGuiCond_FirstUseEver);
        ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), float(std::max(160, window.height() - below - kGap))),
                                 ImGuiCond_FirstUseEver);
        try {
          drawing_panel(s, &*target_edges, show_field);
        } catch (const UserError& e) {
          s.status = e.what();
          ImGui::End();
        }
      }
      // The displacement over the result: from each node of a 32 px grid, where that pixel's
      // colour comes from (the backward field), in cyan.
      if (show_field && s.renderer && !s.renderer->last_field().d.empty()) {
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        const Field& f = s.renderer->last_field();
        for (int y = 16; y < s.target.height; y += 32)
          for (int x = 16; x < s.target.width; x += 32) {
            const glm::vec2 d = f.sample(float(x), float(y));
            const ImVec2 a(float(l.result_x + x), float(l.y + y));
            dl->AddLine(a, ImVec2(a.x + d.x, a.y + d.y), IM_COL32(0, 230, 255, 255), 1.5f);
            dl->AddCircleFilled(a, 1.5f, IM_COL32(0, 230, 255, 255));
          }
      }

      file_menu(s);
      const int timeline_x = kPanelWidth + 2 * kGap;
      ImGui::SetNextWindowPos(ImVec2(float(timeline_x), float(window.height() - kTimelineHeight - kGap)), ImGuiCond_Always);
      ImGui::SetNextWindowSize(ImVec2(float(std::max(240, window.width() - timeline_x - kGap)), float(kTimelineHeight)),
                               ImGuiCond_Always);
      ImGui::Begin("Timeline", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
      if (ImGui::Button(s.playing ? "Pause" : "Play")) s.playing = !s.playing;
      ImGui::SameLine();
      int last = std::max(0, int(s.motion.frames.size()) - 1);
      ImGui::SliderInt("frame", &s.frame, 0, last);
      ImGui::SameLine();
      if (ImGui::Button("Undo") && s.target_drawing.can_undo()) s.target_drawing.undo();
      ImGui::SameLine();
      if (ImGui::Button("Redo") && s.target_drawing.can_redo()) s.target_drawing.redo();
      // The rate --stats prints: presented frames while playing, over the last 30.
      if (!recent_frames.empty())
        ImGui::Text("%.1f fps   %s", recent_frames.size() * 1000.0 / recent_ms, s.status.c_str());
      else
        ImGui::Text("%s", s.status.c_str());
      ImGui::End();

      const auto tp = Clock::now();
      window.end_frame(take || last_shot ? &shot : nullptr);
      present_ms_total += ms_since(tp);
      if (take || last_shot) shot_frame = showing;
      frame_ms_total += ms_since(t0);
      const double ms = ms_since(frame_start);
      frame_start = Clock::now();
      ++shown_frames;
      if ((s.playing || frames_left > 0) && !filling) {
        // The frame rate while playing: a frame that made the renderer (fitting the map,
        // compiling the kernels) is loading, not playing; nor is filling the playback cache.
        if (s.generation == generation) {
          play_seconds += ms / 1000;
          ++play_frames;
          recent_frames.push_back(ms);
          recent_ms += ms;
          if (recent_frames.size() > 30) {
            recent_ms -= recent_frames.front();
            recent_frames.pop_front();
          }
        }
        if (!s.motion.frames.empty()) s.frame = (s.frame + 1) % int(s.motion.frames.size());
        if (frames_left > 0) --frames_left;
      }
      if (take) {
        save_png(actions[next_action].path, shot);
        ++next_action;
      }
      if (exit_after && frames_left == 0 && next_action >= actions.size()) {
        if (!screenshot.empty()) save_png(screenshot, shot);
        break;
      }
    }
    if (stats) {
      const Layout l = layout_of(s);
      std::printf("%.1f fps\n", play_frames > 0 ? play_frames / play_seconds : 0.0);
      if (s.renderer && shown_frames > 0)
        std::printf("per frame: solve %.1f ms, warp %.1f ms, driver pane %.1f ms, compose and present %.1f ms, all %.1f ms\n",
                    s.renderer->solve_ms() / shown_frames, s.renderer->warp_ms() / shown_frames,
                    host_ms_total / shown_frames, present_ms_total / shown_frames, frame_ms_total / shown_frames);
      if (s.renderer && s.renderer->solve_tally().solves > 0)
        std::printf("solves at rest: %s\n", s.renderer->solve_tally().text(s.solve.tolerance).c_str());
      if (s.renderer && s.renderer->interactive_tally().solves > 0)
        std::printf("interactive solves: %s\n", s.renderer->interactive_tally().text(s.solve.tolerance).c_str());
      if (s.renderer && s.renderer->relaxed_frames() > 0)
        std::printf("%d frames relaxed by the fold guard (curve points round a fold left out; no scaling back)\n",
                    s.renderer->relaxed_frames());
      if (s.renderer && s.renderer->limited_frames() > 0)
        std::printf("%d frames limited by the fold guard (their motion scaled back until the field did not fold)\n",
                    s.renderer->limited_frames());
      if (rendered_for_play > 0)
        std::printf("%d frames rendered for playback (as animate renders them), %.1f ms each\n", rendered_for_play,
                    fill_ms / rendered_for_play);
      if (const X11RequestLength x = x11_request_length(); x.queries > 0)
        std::printf("X11 requests held to %u bytes (the server takes %llu): asked %llu times\n",
                    unsigned(kX11RequestWords * 4), (unsigned long long)x.server_words * 4,
                    (unsigned long long)x.queries);
      std::printf("result pane at %d %d size %d %d\n", l.result_x, l.y, s.target.width, s.target.height);
      if (shot_frame >= 0) std::printf("screenshot of frame %d\n", shot_frame);
    }
    if (ctx.validation_enabled() && ctx.validation_messages() > 0)
      throw std::runtime_error(std::to_string(ctx.validation_messages()) + " validation messages");
  });
}

}  // namespace rw::app
