#pragma once
// A contact sheet: images side by side in a grid, each with a few lines of text under it
// (a sweep's frames labelled with their varied values).
#include <string>
#include <vector>

namespace photic {

struct SheetTile {
  std::string image;               // a file readImage() reads (PNG, EXR, ...): its R, G, B, A
  std::vector<std::string> label;  // one line of text each, under the image
};

// Writes the tiles row by row, columns to a row, each cell as large as the largest image,
// over white, as a PNG (atomically, through writeFrame); frames larger than 256 pixels are
// shrunk by a whole factor to fit. Text is drawn with OpenImageIO's
// render_text in the font "DejaVuSans"; when that fails the sheet is still written without
// the labels and the returned string says why ("" when all went well). InputError when an
// image cannot be read or the sheet cannot be written.
std::string writeContactSheet(const std::string& path, const std::vector<SheetTile>& tiles, int columns);

}  // namespace photic
