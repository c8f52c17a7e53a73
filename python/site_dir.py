"""Prints the package folder of this interpreter for an install prefix, relative
to it (python/CMakeLists.txt): Debian's lib/python3/dist-packages for its own
prefix, the folder of sys.path under the prefix (/usr/local:
lib/python3.X/dist-packages), else the posix_prefix scheme's."""
import os
import sys
import sysconfig

prefix = os.path.normpath(os.path.abspath(sys.argv[1]))
found = None
if "deb_system" in sysconfig.get_scheme_names() and prefix == os.path.normpath(sys.base_prefix):
    found = sysconfig.get_path("platlib", "deb_system", vars={"base": prefix, "platbase": prefix})
else:
    under = [p for p in sys.path if p.endswith(("dist-packages", "site-packages"))
             and os.path.normpath(p).startswith(prefix + os.sep)]
    found = under[0] if under else sysconfig.get_path("platlib", "posix_prefix", vars={"base": prefix, "platbase": prefix})
print(os.path.relpath(found, prefix))
