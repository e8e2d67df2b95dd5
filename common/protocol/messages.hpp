// Copyright the hil_bench authors.
//
// The bench's CAN messages: the catalogue (message_catalogue.hpp: ids, field
// tables, structs) and their codec (message_codec.hpp: Encode, Decode,
// Quantize, Receive). Include this header for both, or either one alone.
#pragma once

#include "common/protocol/message_catalogue.hpp"  // IWYU pragma: export
#include "common/protocol/message_codec.hpp"      // IWYU pragma: export
