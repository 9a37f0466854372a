#include "texkit/version.h"

namespace texkit {

const char* version() {
    return TEXKIT_VERSION_STRING;
}

}  // namespace texkit
