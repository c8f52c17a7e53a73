"""The file ParaView loads as a Python plugin (Tools > Manage Plugins > Load
New...): it registers wavamr's reader of ``*.wlt.h5`` and WABBIT files
(wavamr.vtk_reader.WavamrReader, decorated with paraview.util.vtkAlgorithm's
@smproxy when ParaView imports it). The wavamr package must be importable by
ParaView's Python (PYTHONPATH); docs/python.md."""
from wavamr.vtk_reader import WavamrReader  # noqa: F401  (ParaView registers the decorated class)
