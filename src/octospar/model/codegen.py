"""CasADi functions compiled to C (cached on disk) and called through preallocated buffers.

CasADi's ordinary Python call costs tens of microseconds; a function's ``buffer()`` interface
costs about one. :class:`FastFunction` binds numpy arrays to a function's inputs and outputs
once, so a filter or a plant step can run thousands of times a second from Python.
"""

from __future__ import annotations

import collections
import contextlib
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np


def content_key(fn: ca.Function) -> str:
    """Hash of what a function computes (its serialised expression graph, name excluded)."""
    ins: list[Any] = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()  # SX or MX: casadi overloads take either
    anon = ca.Function("f", ins, fn.call(ins))
    return hashlib.sha1(anon.serialize().encode()).hexdigest()[:16]


def content_named(fn: ca.Function, prefix: str | None = None) -> ca.Function:
    """``fn`` renamed ``prefix_<content key>``: equal names now mean equal functions.

    Compiled libraries are cached by name in a process and their C helper symbols are
    prefixed by it, so two different functions must never share a name; functions derived
    from this one (``mapaccum``, Jacobians) inherit the key through their names.
    """
    ins: list[Any] = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()  # SX or MX: casadi overloads take either
    name = f"{prefix or fn.name()}_{content_key(fn)}"
    return ca.Function(name, ins, fn.call(ins), fn.name_in(), fn.name_out())


def cache_dir(kind: str) -> Path:
    """Folder for compiled code (``$OCTOSPAR_CACHE`` or ``~/.cache/octospar``)."""
    root = os.environ.get("OCTOSPAR_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "octospar")
    path = Path(root) / kind
    path.mkdir(parents=True, exist_ok=True)
    return path


_COMPILED = [0]
_log = logging.getLogger(__name__)
#: whether this process has warned that it runs uncompiled CasADi, and said that it compiles (once is enough)
_WARNED_UNCOMPILED = [False]
_ANNOUNCED = [False]
#: what the generated functions' names say, for the notice of a long compile
_WHAT = {"pose_ocp": "the pose NMPC", "attitude_ocp": "the attitude NMPC", "position_ocp": "the position NMPC"}
#: C files larger than this [bytes] get a notice of their own before gcc starts (the pose NMPC's linearisation,
#: 3.3 MB, took 41 s on an idle core and over 2 min on a loaded one; the cascade's files take 1-10 s each)
NOTICE_C_BYTES = 1_000_000

#: gcc passes that take most of the time on a large generated file and gain little on its straight-line
#: code: the pose NMPC's 3.3 MB linearisation compiled in 41 s without them, 182 s with (-O3), and ran 4 %
#: slower (1.05 ms against 1.01 ms a call, interleaved medians)
LEAN_FLAGS = ("-fno-tree-ch", "-fno-tree-vrp", "-fno-thread-jumps", "-fno-gcse", "-fno-gcse-after-reload",
              "-fno-tree-pre")  # fmt: skip
#: C files larger than this [bytes] are compiled with :data:`LEAN_FLAGS`
LARGE_C_BYTES = 1_000_000


def has_avx2() -> bool:
    """Whether this machine's CPU has AVX2 (Linux's /proc/cpuinfo; False where it cannot tell)."""
    try:
        return " avx2" in Path("/proc/cpuinfo").read_text()
    except OSError:
        return False


#: AVX2 where the CPU has it: with -ffp-contract=off the same operations, so the same numbers as a build without
#: it, in fewer instructions (the spar plant's ten steps 33 us instead of 39, the filters' sample 2 us less)
TARGET_FLAGS: tuple[str, ...] = ("-mavx2",) if has_avx2() else ()
#: gcc flags of every generated function. CasADi's helpers (casadi_sq, casadi_fmax, ...) are global functions,
#: which -fPIC may not inline without -fno-semantic-interposition: with it the spar plant's ten steps took
#: 39 us instead of 51 us, the numbers the same bit for bit. No fused multiply-adds, which gcc makes by default
#: where the target has them (aarch64): every build computes the numbers of an x86-64 one
CFLAGS = ("-O3", "-fno-semantic-interposition", "-ffp-contract=off", *TARGET_FLAGS)
#: in the cached libraries' names, so a change of flags compiles again
_FLAGS_TAG = hashlib.sha1(" ".join((*CFLAGS, *LEAN_FLAGS, str(LARGE_C_BYTES))).encode()).hexdigest()[:6]


def compiled_count() -> int:
    """How many libraries this process has compiled with gcc so far (cache misses)."""
    return _COMPILED[0]


def _uncompiled(why: str) -> None:
    """Warn, once per process, that the loop falls back to CasADi's virtual machine."""
    if not _WARNED_UNCOMPILED[0]:
        _WARNED_UNCOMPILED[0] = True
        _log.warning(f"{why}: running uncompiled CasADi instead, several times slower (a C compiler such as gcc "
                     "compiles the plant, filters and MPCs)")  # fmt: skip


def _notice(stem: str, c_bytes: int, folder: Path) -> None:
    """Say that a compile starts: the first of a process, and any long one (logger ``octospar.model.codegen``,
    at INFO: the command line shows it on stderr; a library user sees it only if they ask for it)."""
    if not _ANNOUNCED[0]:
        _ANNOUNCED[0] = True
        _log.info(f"compiling the model's functions to C (first run only, cached in {folder.parent})")
    if c_bytes > NOTICE_C_BYTES:
        prefix = stem.rsplit("_", 1)[0]
        what = next((v for k, v in _WHAT.items() if prefix.startswith(k)), prefix)
        _log.info(f"compiling {what} to C ({c_bytes / 1e6:.1f} MB of code): 1-3 minutes, once")


def build_library(
    cc: str, c_file: Path, out: Path, lib: Path, flags: tuple[str, ...], libs: tuple[str, ...] = ()
) -> str | None:
    """Compile ``c_file`` into the shared library ``out`` and move it to ``lib`` (atomic: parallel workers
    never load a half-written file); None, or the compiler's last line of error."""
    proc = subprocess.run([cc, *flags, "-fPIC", "-shared", str(c_file), "-o", str(out), *libs],
                          capture_output=True, text=True)  # fmt: skip
    if proc.returncode != 0:
        return (proc.stderr.strip().splitlines() or ["?"])[-1]
    _COMPILED[0] += 1
    os.replace(out, lib)
    return None


def _compile(fn: ca.Function, kind: str) -> ca.Function | None:
    """C-compile ``fn`` with :data:`CFLAGS` (and :data:`LEAN_FLAGS` for a large file), cached on disk by its name,
    CasADi's version and a tag of the flags; None if no compiler works.

    Only :func:`native` calls it, with ``fn`` renamed by :func:`content_named`: the name says what ``fn``
    computes, and for one CasADi version the same expression graph gives the same C code, so a cached
    library is loaded without generating its code (which took 0.12 s of a process's first cascade
    flight, profiled).
    """
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        _uncompiled("no C compiler (gcc or cc) found")
        return None
    # The C file's name prefixes every helper symbol: it must differ between functions, or two
    # loaded libraries would resolve each other's helpers (the dynamic linker takes the first).
    stem = fn.name()
    lib = cache_dir(kind) / f"{stem}_casadi{ca.CasadiMeta.version()}_{_FLAGS_TAG}.so"
    if not lib.exists():
        with tempfile.TemporaryDirectory(dir=lib.parent) as tmp:
            gen = ca.CodeGenerator(f"{stem}.c", {"with_header": False})
            gen.add(fn)
            gen.generate(tmp + os.sep)
            c_file = Path(tmp) / f"{stem}.c"
            out = Path(tmp) / lib.name
            size = c_file.stat().st_size
            lean = LEAN_FLAGS if size > LARGE_C_BYTES else ()
            _notice(stem, size, lib.parent)
            error = build_library(cc, c_file, out, lib, (*CFLAGS, *lean))
            if error is not None:  # a compiler that does not know one of CFLAGS: -O3 alone (still no contraction)
                error = build_library(cc, c_file, out, lib, ("-O3", *lean))
            if error is not None:
                _uncompiled(f"{cc} could not compile {stem}.c ({error[:120]})")
                return None
    try:
        return ca.external(fn.name(), str(lib))
    except RuntimeError:
        _uncompiled(f"{lib} could not be loaded")
        return None


def dense_outputs(fn: ca.Function) -> ca.Function:
    """``fn`` with every output made dense (a buffer holds all entries, not just the nonzeros)."""
    if all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out())):
        return fn
    ins: list[Any] = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()  # SX or MX: casadi overloads take either
    outs = fn.call(ins)
    return ca.Function(fn.name(), ins, [ca.densify(o) for o in outs], fn.name_in(), fn.name_out())


_NATIVE: dict[tuple[str, str, bool], tuple[ca.Function, bool]] = {}
#: the latest lookups by the function object (held, so that its id stays its own): a cached builder's function
#: (the filters' steps) is hashed once per process, not once per flight (8-10 ms each)
_RECENT: collections.OrderedDict[tuple[int, str, bool], tuple[ca.Function, tuple[ca.Function, bool]]] = (
    collections.OrderedDict()
)
_RECENT_SIZE = 64


def latest(cache: collections.OrderedDict, key: Any, build: Callable[[], Any], size: int) -> Any:
    """``cache[key]``, built by ``build()`` where it is missing; the cache keeps its ``size`` latest keys.

    Parameters
    ----------
    cache
        The cache, oldest key first.
    key
        Hashable key.
    build
        Makes the value where the key is missing.
    size
        Keys kept at most.

    Returns
    -------
    Any
        The value (a thread that drops the key meanwhile only costs a later rebuild).
    """
    value = cache.get(key)
    if value is None:
        value = cache[key] = build()
        if len(cache) > size:
            cache.popitem(last=False)
    with contextlib.suppress(KeyError):
        cache.move_to_end(key)
    return value


def native(fn: ca.Function, compiled: bool = True, kind: str = "functions") -> tuple[ca.Function, bool]:
    """``fn`` compiled (once per process and content), or ``fn`` itself; and whether it is compiled.

    The latest lookups are kept by the function object itself (:data:`_RECENT_SIZE` of them), so a function
    from a cached builder is hashed once per process, not once per call.
    """

    def look_up() -> tuple[ca.Function, tuple[ca.Function, bool]]:
        named = content_named(fn, fn.name())
        key = (named.name(), kind, compiled)
        if key not in _NATIVE:
            lib = _compile(named, kind) if compiled else None
            _NATIVE[key] = (lib, True) if lib is not None else (fn, False)
        return fn, _NATIVE[key]  # fn held: its id stays its own while the entry lives

    return latest(_RECENT, (id(fn), kind, compiled), look_up, _RECENT_SIZE)[1]


class FastFunction:
    """A CasADi function bound to numpy buffers.

    Parameters
    ----------
    fn
        The function; compiled when ``compiled`` and a C compiler is available.
    compiled
        Try to compile it.
    shared
        Optional ``{input index: array}``: arrays (Fortran order, the input's shape) to use as those
        input buffers, e.g. another function's outputs, so one function reads what the other wrote.
    native_fn
        ``native(fn, ...)`` if the caller has it already (then ``compiled`` and ``kind`` are not used):
        looking it up hashes ``fn``, which for a large function costs milliseconds.

    Calling it copies the arguments into the input buffers, runs the function and returns the
    output buffers (arrays that the next call overwrites: copy what you keep).
    """

    def __init__(self, fn: ca.Function, compiled: bool = True, kind: str = "functions",
                 shared: dict[int, np.ndarray] | None = None, native_fn: tuple[ca.Function, bool] | None = None):  # fmt: skip
        fn = dense_outputs(fn)
        self.fn, self.is_compiled = native_fn if native_fn is not None else native(fn, compiled, kind)
        shape = lambda sp: (sp.size1(),) if sp.size2() == 1 else (sp.size1(), sp.size2())  # noqa: E731
        shared = shared or {}
        self.inputs = [shared.get(i, np.zeros(shape(fn.sparsity_in(i)), order="F")) for i in range(fn.n_in())]
        for i, a in shared.items():
            if a.shape != shape(fn.sparsity_in(i)) or not a.flags.f_contiguous:
                raise ValueError(f"{fn.name()}: shared input {i} must be a Fortran-ordered {shape(fn.sparsity_in(i))}")
        self.outputs = [np.zeros(shape(fn.sparsity_out(i)), order="F") for i in range(fn.n_out())]
        for i in range(fn.n_in()):
            if fn.sparsity_in(i).nnz() != self.inputs[i].size:
                raise ValueError(f"{fn.name()}: input {i} must be dense")
        for i in range(fn.n_out()):
            if fn.sparsity_out(i).nnz() != self.outputs[i].size:
                raise ValueError(f"{fn.name()}: output {i} must be dense")
        self._buf, self._trigger = self.fn.buffer()
        for i, a in enumerate(self.inputs):
            # casadi's stub wants a size argument the SWIG wrapper takes from the memoryview itself; numpy's
            # stub declares ndarray.__buffer__ only for Python >= 3.12
            self._buf.set_arg(i, memoryview(a.reshape(-1, order="F")))  # type: ignore[call-arg, arg-type]
        for i, a in enumerate(self.outputs):
            self._buf.set_res(i, memoryview(a.reshape(-1, order="F")))  # type: ignore[call-arg, arg-type]  # as above

    def __call__(self, *args) -> list[np.ndarray]:
        """Copy ``args`` into the input buffers, run, return the output buffers."""
        for dst, src in zip(self.inputs, args):
            if src is not None:  # None: leave that buffer as it is (shared with another function)
                dst[...] = src
        self._trigger()
        return self.outputs

    def trigger(self) -> list[np.ndarray]:
        """Run on the input buffers as they are (write ``inputs[i][...]`` first); return the outputs."""
        self._trigger()
        return self.outputs
