// SPDX-License-Identifier: BSD-3-Clause
// Reading a whole input file, with the message the sweep files' readers share.
#pragma once

#include <string>

namespace flinq::io {

/// The file's bytes; InvalidArgument naming the file when it is missing or unreadable.
std::string ReadTextFile(const std::string& path);

}  // namespace flinq::io
