#include "wavamr/io/quiet.h"

namespace wavamr {

void quietLibraryMessages() {
#if !defined(WAVAMR_HAVE_VTK) || WAVAMR_HAVE_VTK
    quietVtkMessages();
#endif
    quietHdf5Messages();
#if !defined(WAVAMR_HAVE_OPENVDB) || WAVAMR_HAVE_OPENVDB
    quietOpenVdbMessages();
#endif
}

}  // namespace wavamr
