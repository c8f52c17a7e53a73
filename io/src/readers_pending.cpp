// Temporary: the readers below land with the readers change (raw, vti, nrrd, h5).
#include "readers.h"
#include "wavamr/error.h"
namespace wavamr::detail {
Volume readRaw(const std::string& path, const ReadOptions&) { throw InputError(fileMessage(path, ".raw reader not built yet")); }
Volume readVti(const std::string& path) { throw InputError(fileMessage(path, ".vti reader not built yet")); }
Volume readNrrd(const std::string& path) { throw InputError(fileMessage(path, ".nrrd reader not built yet")); }
Volume readHdf5Dataset(const std::string& path, const std::string&) { throw InputError(fileMessage(path, "HDF5 dataset reader not built yet")); }
}
