// The annotation formats `synmov dataset` writes, as text: MOTChallenge rows and seqinfo.ini,
// COCO run-length masks. Pure functions of the truth, kept apart from the frame loop; they are
// read back by tests/python/test_dataset.py with an independent decoder and numpy.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "synmov/lib.h"

namespace synmov::apps {

/// COCO's compressed RLE string of a binary mask `box_mask` (non-zero = set) placed at (x0, y0)
/// in an image of width x height: runs over the image's pixels in column-major order (x outer,
/// y inner), starting with a run of zeros, each run written as pycocotools' maskApi writes it
/// (rleToString: from the third run on the difference to the run two before, in 5-bit groups
/// with a continuation bit, offset by 48).
std::string coco_rle(const Image<std::uint8_t>& box_mask, int x0, int y0, int width, int height);

/// One MOTChallenge ground-truth row "frame,id,left,top,width,height,conf,class,visibility":
/// frame >= 1, 1-based pixel coordinates of the box's top-left pixel (MOTChallenge's
/// convention), width and height in pixels, conf 1 (evaluated), class 1 (pedestrian).
std::string mot_row(int frame, std::uint32_t id, double left, double top, double width,
                    double height, double visibility);

/// MOTChallenge seqinfo.ini.
std::string mot_seqinfo(const std::string& name, double fps, int length, int width, int height,
                        const std::string& image_ext, int first_synmov_frame);

}  // namespace synmov::apps
