#include "wavamr/io/quiet.h"

namespace wavamr {

void quietLibraryMessages() {
    quietVtkMessages();
    quietHdf5Messages();
    quietOpenVdbMessages();
}

}  // namespace wavamr
