# VTK (the reference reader of the .vtu/.vtk tests) and zlib: the tests use them directly.
wavamr_add_test(test_io wavamr::io wavamr::io_vtk wavamr::io_vdb ${VTK_LIBRARIES} ZLIB::ZLIB)
# The command-line checks (exit status, no partial output) run the tool.
add_dependencies(test_io wavamr)
# VTK's .vti reader is the oracle of our own (vti_vtk_oracle.cpp), in the tests only.
target_link_libraries(test_io PRIVATE VTK::IOXML VTK::CommonDataModel)
