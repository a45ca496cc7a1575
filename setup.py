"""Install-time build of the kernel's ahead-of-time extension (issue 13); the rest of the
package's metadata is in pyproject.toml.

``pip install -e .`` (or building a wheel) compiles the kernel's entry points
(:data:`multifric._aot.ENTRIES`) with ``numba.pycc`` into ``multifric/_kernel_aot*.so``
and stamps it with the digest of the sources it was built from (about 1 min on 2 cores),
so that a first run does not spend that minute compiling.  If the build fails (no C
compiler, an unsupported numba, ...) the install still succeeds: the message says why,
and the kernel is then compiled just in time on first use (``multifric._aot.status()``
says why; pip shows the build's messages with ``pip install -v``).  ``MULTIFRIC_AOT=0`` at
install skips the build.
"""

import os
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


class BuildKernelAOT(build_ext):
    """``build_ext`` whose one extension is compiled by :func:`multifric._aot.build`."""

    def build_extension(self, ext):
        out = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        if os.environ.get("MULTIFRIC_AOT", "1").strip() == "0":
            print("multifric: MULTIFRIC_AOT=0: the ahead-of-time kernel is not built",
                  file=sys.stderr)
            return
        sys.path.insert(0, os.path.join(HERE, "src"))
        try:
            from multifric import _aot
            _aot.build(os.path.dirname(out), os.path.basename(out))
        except Exception as e:      # the install must not fail for want of the extension
            print(f"multifric: the ahead-of-time kernel was not built ({type(e).__name__}: "
                  f"{str(e).splitlines()[0] if str(e) else ''}); the kernel is compiled just "
                  "in time on first use instead", file=sys.stderr)


# optional: an install whose build failed or was skipped has no extension to copy into an
# editable install's source tree, and must still succeed
setup(ext_modules=[Extension("multifric._kernel_aot", sources=[], optional=True)],
      cmdclass={"build_ext": BuildKernelAOT})
