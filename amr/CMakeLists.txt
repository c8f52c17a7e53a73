# AMR completion of a wavelet field: leaf-cell tree, node set, node values,
# cell meshes (voxel / six-tetra) that the writers in io/ take.
wavamr_module(amr wavamr::wavelet)
