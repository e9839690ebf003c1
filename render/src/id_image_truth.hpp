#pragma once
// The ground truth counted over an object-id image (LabRenderer's id pass): which pixels show the
// green rectangle, the yellow strip in the bottom band and the distractors, their centroids and
// the green floor area they cover. Apart from the renderer so that its fast path can be tested
// against the plain one.

#include <cstddef>
#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "speedy/render/ground_truth.hpp"

namespace speedy::render {

// Rows of object ids (ObjectId values): pixel (row, col)'s id at
// ids[row * row_step_bytes + col * pixel_bytes]; pixel_bytes 1 (an id image) or 4 (the red byte of
// a BGRA read-back, the other three bytes ignored).
struct IdImage {
  const std::uint8_t* ids = nullptr;
  int pixel_bytes = 1;
  std::size_t row_step_bytes = 0;
  int width_px = 0;
  int height_px = 0;
};

// The truth of `image`: green centroid, pixels and visible fraction (the green pixels' floor areas
// from `pixel_area_mm2`, CV_64FC1 of the image's size, summed in row-major order, against
// `green_area_mm2`), the yellow pixels and mean column in the bottom robot::kBottomBandRows rows,
// the distractor pixels. With `wide_vectors` (and AVX2 on the CPU) runs of pixels that show none
// of them are skipped a vector at a time; the same pixels are counted in the same order either
// way. Throws std::invalid_argument for pixel_bytes other than 1 or 4 or an area image of another
// type or size.
GroundTruth truthFromIdImage(const IdImage& image, const cv::Mat& pixel_area_mm2,
                             double green_area_mm2, bool wide_vectors = true);

}  // namespace speedy::render
