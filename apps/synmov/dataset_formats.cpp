#include "dataset_formats.h"

#include <cstdio>

namespace synmov::apps {

namespace {

// Column-major runs of a mask placed at (x0, y0) in a width x height image; zeros first.
std::vector<std::uint32_t> runs_of(const Image<std::uint8_t>& m, int x0, int y0, int width,
                                   int height) {
  std::vector<std::uint32_t> runs;
  std::uint8_t current = 0;
  std::uint32_t length = 0;
  for (int x = 0; x < width; ++x)
    for (int y = 0; y < height; ++y) {
      const int u = x - x0, v = y - y0;
      const std::uint8_t bit =
          (u >= 0 && v >= 0 && u < m.width && v < m.height && m.at(u, v) != 0) ? 1 : 0;
      if (bit != current) {
        runs.push_back(length);
        length = 0;
        current = bit;
      }
      ++length;
    }
  runs.push_back(length);
  return runs;
}

std::string encode_runs(const std::vector<std::uint32_t>& runs) {
  std::string s;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    long long x = runs[i];
    if (i > 2) x -= runs[i - 2];
    // 5 bits at a time, least significant first; bit 0x20 says another group follows. The
    // last group's sign bit (0x10) must match the value's sign, so a value whose remaining
    // bits are all 0 (positive) or all 1 (negative, arithmetic shift) ends the number.
    for (bool more = true; more;) {
      long long c = x & 0x1f;
      x >>= 5;
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s += char(c + 48);
    }
  }
  return s;
}

}  // namespace

std::string coco_rle(const Image<std::uint8_t>& box_mask, int x0, int y0, int width, int height) {
  return encode_runs(runs_of(box_mask, x0, y0, width, height));
}

std::string mot_row(int frame, std::uint32_t id, double left, double top, double width,
                    double height, double visibility) {
  char buf[160];
  // %.10g: integer boxes print as integers, amodal (vertex) boxes keep their fraction.
  std::snprintf(buf, sizeof buf, "%d,%u,%.10g,%.10g,%.10g,%.10g,1,1,%.6f\n", frame, id, left, top,
                width, height, visibility);
  return buf;
}

std::string mot_seqinfo(const std::string& name, double fps, int length, int width, int height,
                        const std::string& image_ext, int first_synmov_frame) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "[Sequence]\nname=%s\nimDir=img1\nframeRate=%.10g\nseqLength=%d\nimWidth=%d\n"
                "imHeight=%d\nimExt=%s\n; synmov: frame n of this sequence is synmov frame "
                "%d + n - 1, at time (%d + n - 1) / frameRate s\nsynmovFirstFrame=%d\n",
                name.c_str(), fps, length, width, height, image_ext.c_str(), first_synmov_frame,
                first_synmov_frame, first_synmov_frame);
  return buf;
}

}  // namespace synmov::apps
