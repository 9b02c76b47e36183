// The tests' outside truth for tracking on real footage (issue 16): dlib's 68-point face
// landmarks (iBUG 300-W layout, shape_predictor_68_face_landmarks.dat from Debian's
// libdlib-data) on every frame of a range of a video, written as JSON. Not part of rotowarp
// and not a dependency of it: built only when asked for (ROTOWARP_LANDMARKS, CMakeLists.txt),
// run once, and its output committed under tests/data/, with the frames where dlib is visibly
// wrong listed as "untrusted" by the person who looked at the sheets (whole frames), and the
// landmarks off their feature per frame as "untrusted_landmarks" (sheets: review_sheets.py).
//
//   cmake -S . -B build-landmarks -DROTOWARP_LANDMARKS=ON -DROTOWARP_TESTS=OFF && cmake --build build-landmarks --target rotowarp_landmarks
//   build-landmarks/rotowarp_landmarks VIDEO FIRST LAST OUT.json [SHEET_DIR]
//
// Frames are read in order with OpenCV's VideoCapture and counted from 0, as rotowarp's
// FrameSource counts them. The face box is dlib's HOG detector's largest box; where it finds
// none, the box of the nearest frame where it found one (marked "detected": false). With
// SHEET_DIR, every frame is also written with its landmarks drawn.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s VIDEO FIRST LAST OUT.json [SHEET_DIR]\n", argv[0]);
    return 2;
  }
  const std::string video = argv[1], out_path = argv[4], sheet = argc > 5 ? argv[5] : "";
  const int first = std::atoi(argv[2]), last = std::atoi(argv[3]);
  cv::VideoCapture cap(video);
  if (!cap.isOpened()) {
    std::fprintf(stderr, "%s: cannot open\n", video.c_str());
    return 2;
  }
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize("/usr/share/dlib/shape_predictor_68_face_landmarks.dat") >> predictor;
  // Detect first, then fill the frames without a box from the nearest frame with one (before or
  // after): the detector misses the three-quarter view of shot 2's first frames, which the
  // predictor still fits from a box nearby.
  std::vector<cv::Mat> frames;
  std::vector<int> indices;
  std::vector<dlib::rectangle> boxes;
  std::vector<bool> detected;
  cv::Mat bgr;
  for (int index = 0; index <= last && cap.read(bgr); ++index) {
    if (index < first) continue;
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    dlib::cv_image<unsigned char> img(gray);
    // Upsampled once: the faces of shot 2 are about 100 px wide, near the detector's 80 px window.
    const std::vector<dlib::rectangle> faces = detector(img, 1);
    dlib::rectangle box;
    bool found = false;
    for (const dlib::rectangle& r : faces)
      if (!found || r.area() > box.area()) box = r, found = true;
    frames.push_back(bgr.clone());
    indices.push_back(index);
    boxes.push_back(box);
    detected.push_back(found);
    std::fprintf(stderr, "\rdetecting frame %d", index);
  }
  std::fprintf(stderr, "\n");
  const int n = int(frames.size());
  std::vector<dlib::rectangle> filled = boxes;
  for (int i = 0; i < n; ++i) {
    if (detected[size_t(i)]) continue;
    for (int d = 1; d < n; ++d) {
      if (i - d >= 0 && detected[size_t(i - d)]) { filled[size_t(i)] = boxes[size_t(i - d)]; break; }
      if (i + d < n && detected[size_t(i + d)]) { filled[size_t(i)] = boxes[size_t(i + d)]; break; }
    }
  }
  std::ofstream out(out_path);
  out << "{\"format\": \"rotowarp.landmarks/1\", \"model\": \"dlib shape_predictor_68_face_landmarks\",\n"
      << " \"first\": " << first << ", \"last\": " << last << ",\n \"frames\": [\n";
  for (int i = 0; i < n; ++i) {
    cv::Mat& frame = frames[size_t(i)];
    cv::Mat gray;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    dlib::cv_image<unsigned char> img(gray);
    const dlib::full_object_detection shape = predictor(img, filled[size_t(i)]);
    out << (i ? ",\n" : "") << "  {\"index\": " << indices[size_t(i)]
        << ", \"detected\": " << (detected[size_t(i)] ? "true" : "false") << ", \"points\": [";
    for (unsigned p = 0; p < shape.num_parts(); ++p) {
      // dlib's part coordinates are whole pixel indices, as rotowarp's (the centre of the top-left pixel is 0, 0).
      out << (p ? ", " : "") << "[" << shape.part(p).x() << ", " << shape.part(p).y() << "]";
      if (!sheet.empty()) cv::circle(frame, {int(shape.part(p).x()), int(shape.part(p).y())}, 1, {0, 255, 0}, -1);
    }
    out << "]}";
    if (!sheet.empty()) {
      cv::putText(frame, std::to_string(indices[size_t(i)]) + (detected[size_t(i)] ? "" : " (box kept)"), {10, 30},
                  cv::FONT_HERSHEY_SIMPLEX, 1, {0, 0, 255}, 2);
      char name[64];
      std::snprintf(name, sizeof name, "/%06d.png", indices[size_t(i)]);
      cv::imwrite(sheet + name, frame);
    }
  }
  out << "\n ]}\n";
  std::fprintf(stderr, "\n");
  return 0;
}
