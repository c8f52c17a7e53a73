#include <hdf5.h>

#include <mutex>

#include "wavamr/io/quiet.h"

namespace wavamr {

void quietHdf5Messages() {
    static std::once_flag once;
    std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

}  // namespace wavamr
