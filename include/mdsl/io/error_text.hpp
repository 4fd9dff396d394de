// The reason of a failed system call, for the messages of the writers: "No space left on device"
// says what to do, "cannot write" alone does not.
#pragma once

#include <cstring>
#include <string>

namespace mdsl {

// strerror(err) read right after the failing call; errno 0 (a stream that failed earlier without
// saying why) gives a neutral text rather than "Success".
inline std::string system_error_text(int err) {
    return err != 0 ? std::string(std::strerror(err)) : std::string("write error (no reason given by the system)");
}

}  // namespace mdsl
