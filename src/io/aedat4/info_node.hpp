#pragma once
// The IOHeader's infoNode: the XML text in which DV names a file's streams. Internal to the library.
//
//     <dv version="2.0"><node name="outInfo" ...>
//         <node name="0" ...><attr key="typeIdentifier" type="string">EVTS</attr> ...
//             <node name="info" ...><attr key="sizeX" type="int">320</attr><attr key="sizeY" ...>240</attr>

#include <string>
#include <string_view>
#include <vector>

#include "ergbd/io/events.hpp"

namespace ergbd::detail::aedat4 {

struct StreamInfo {
    int id = 0;
    std::string type;    ///< typeIdentifier: "EVTS", "TRIG", "IMUS", "FRME", ...
    std::string name;    ///< originalOutputName ("events", "triggers", ...)
    std::string source;  ///< info/source, the camera ("DVXplorer_DXB00010")
    Geometry geometry;   ///< info/sizeX and sizeY, if given
};

/// The streams of outInfo that have a typeIdentifier, in id order. Throws std::invalid_argument saying what is wrong:
/// XML that is not well formed, no outInfo node, a stream name that is no number, a size that is no positive int16.
std::vector<StreamInfo> parse_info_node(std::string_view xml);

}  // namespace ergbd::detail::aedat4
