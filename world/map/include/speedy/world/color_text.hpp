#pragma once
// A colour as the .map format writes it (Color=0x00a651): the map reader and writer and the
// configuration file's colour keys share this one form.

#include <optional>
#include <string>
#include <string_view>

#include "speedy/world/lab_map.hpp"

namespace speedy::world::map_text {

// "0xRRGGBB".
std::string formatColor(RgbColor color);
// "0xRRGGBB" (or "0XRRGGBB"); empty for any other text.
std::optional<RgbColor> parseColor(std::string_view text);

}  // namespace speedy::world::map_text
