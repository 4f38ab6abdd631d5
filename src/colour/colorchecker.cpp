#include "ergbd/colour/colorchecker.hpp"

namespace ergbd::colour {

const std::array<std::array<int, 3>, 24>& colorchecker_srgb() {
    static const std::array<std::array<int, 3>, 24> kPatches{{
        {115, 82, 68},   {194, 150, 130}, {98, 122, 157},  {87, 108, 67},   {133, 128, 177}, {103, 189, 170},
        {214, 126, 44},  {80, 91, 166},   {193, 90, 99},   {94, 60, 108},   {157, 188, 64},  {224, 163, 46},
        {56, 61, 150},   {70, 148, 73},   {175, 54, 60},   {231, 199, 31},  {187, 86, 149},  {8, 133, 161},
        {243, 243, 242}, {200, 200, 200}, {160, 160, 160}, {122, 122, 121}, {85, 85, 85},    {52, 52, 52},
    }};
    return kPatches;
}

}  // namespace ergbd::colour
