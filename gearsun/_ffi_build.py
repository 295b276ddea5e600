"""Generate the cffi API-mode C source of the ``gearsun._gearsun_cffi`` module.

Run by meson at build time: ``python _ffi_build.py gearsun.h out.c``.  The
declarations come verbatim from the block between the ``GS_CDEF`` markers of
the public header, so the binding cannot drift from the C API.
"""

import sys
from pathlib import Path

import cffi


def cdef_from_header(header: Path) -> str:
    """Return the declarations between the GS_CDEF markers of ``header``."""
    text = header.read_text()
    begin = text.index("/* GS_CDEF_BEGIN */") + len("/* GS_CDEF_BEGIN */")
    end = text.index("/* GS_CDEF_END */")
    return text[begin:end]


def main(header: str, output: str) -> None:
    """Write the C source of the binding for ``header`` to ``output``."""
    ffibuilder = cffi.FFI()
    ffibuilder.cdef(cdef_from_header(Path(header)))
    ffibuilder.set_source("gearsun._gearsun_cffi", '#include "gearsun.h"')
    ffibuilder.emit_c_code(output)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
