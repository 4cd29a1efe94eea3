"""Build LAMMPS with KOKKOS (OpenMP or CUDA) and the project's styles, into a cache folder.

``lammps-susp build-lammps --kokkos openmp|cuda`` calls :func:`build`. One build is one
folder of the cache (``$LAMMPS_SUSP_CACHE``, else ``$XDG_CACHE_HOME/lammps-susp``, else
``~/.cache/lammps-susp``), named by a digest of everything that goes into it (the LAMMPS and
Kokkos sources, backend, GPU architecture, compiler, MPI, options), so that a second call
with the same inputs finds it and builds nothing::

    <cache>/kokkos-<backend>-<digest>/
        source/        LAMMPS (cmake/, src/, python/, lib/kokkos) as built, styles pruned
        build/         the CMake build folder (liblammps.so, lmp)
        python/lammps/ LAMMPS's Python module with liblammps.so beside it
        plugin/        suspkkplugin.so: the CPU styles and their KOKKOS twins
        build.log      everything CMake, the compilers and the linker printed
        build.json     the inputs, the times, the paths (a finished build only)

The project's styles are a plugin built with exactly the compiler command LAMMPS's own
KOKKOS files were built with (from ``compile_commands.json``), so it is rebuilt in seconds
to minutes when only ``custom_src/`` changes, without rebuilding LAMMPS.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from typing import Any
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import environment
from .errors import SetupError

log = logging.getLogger(__name__)

BACKENDS = ("openmp", "cuda")
#: LAMMPS packages the scenes use (KOKKOS and PLUGIN are the build's own)
PACKAGES = ("KOKKOS", "PLUGIN", "RIGID", "MOLECULE")
#: the archives of the shared sources folder (its README gives origin and checksums)
DEFAULT_ARCHIVES = {"lammps": "lammps-*.tar.*", "kokkos": "kokkos-*.tar.*"}
PLUGIN_NAME = "suspkkplugin.so"
RECORD = "build.json"
#: KOKKOS style files kept when pruning (with everything they include): what the rendered
#: inputs can use. The others (about 100 of 130 in a build with these packages) are removed
#: from the build's copy of the source, which makes the CUDA build about twice as fast and
#: its library small enough to carry to a GPU machine.
KEEP_STYLES = (
    "atom_vec_atomic",
    "atom_vec_bond",
    "atom_vec_molecular",
    "atom_vec_hybrid",
    "fix_nve",
    "fix_nve_noforce",
    "fix_gravity",
    "fix_setforce",
    "fix_property_atom",
    "fix_momentum",
    "fix_nh",
    "fix_nh_sphere",
    "fix_minimize",
    "compute_temp",
    "compute_coord_atom",
    "pair_hybrid",
    "pair_hybrid_overlay",
    "region_block",
    "region_sphere",
    "min_cg",
)
STYLE_PREFIXES = (
    "angle_",
    "atom_vec_",
    "bond_",
    "compute_",
    "dihedral_",
    "fix_",
    "improper_",
    "min_",
    "pair_",
    "region_",
    "npair_",
)
#: LAMMPS 2026 uses Kokkos 5's name host_mirror_type; Kokkos 4.7 calls it HostMirror
MIRROR_PATCH = (
    "containers/src/Kokkos_UnorderedMap.hpp",
    "  using HostMirror =\n      UnorderedMap<Key, Value, host_mirror_space, Hasher, EqualTo>;\n",
    "  using host_mirror_type = HostMirror;\n",
)


@dataclass(frozen=True)
class Build:
    """A finished KOKKOS build of LAMMPS (what build.json records)."""

    folder: Path
    backend: str
    arch: str | None
    lammps_version: str
    lmp: Path
    library: Path
    python_dir: Path
    plugin: Path
    kokkos_devices: str
    seconds: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)

    @property
    def gpu(self) -> bool:
        return self.backend == "cuda"

    def to_json(self) -> dict:
        d = asdict(self)
        return {k: (str(v) if isinstance(v, Path) else v) for k, v in d.items()}

    @classmethod
    def from_json(cls, d: dict) -> "Build":
        paths = ("folder", "lmp", "library", "python_dir", "plugin")
        fields: dict[str, Any] = {
            k: (Path(v) if k in paths else v) for k, v in d.items() if k in cls.__dataclass_fields__
        }
        return cls(**fields)


def cache_root() -> Path:
    """The cache folder of builds."""
    if os.environ.get("LAMMPS_SUSP_CACHE"):
        return Path(os.environ["LAMMPS_SUSP_CACHE"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "lammps-susp"


def shared_sources() -> Path | None:
    """The folder of the default source archives: $LAMMPS_SUSP_SOURCES, else
    ../shared/sources or ./shared/sources seen from the current folder (a checkout's root)."""
    candidates = [os.environ.get("LAMMPS_SUSP_SOURCES"), "../shared/sources", "shared/sources"]
    for c in candidates:
        if c and Path(c).is_dir():
            return Path(c).resolve()
    return None


def _default_source(what: str) -> Path:
    folder = shared_sources()
    found = sorted(folder.glob(DEFAULT_ARCHIVES[what])) if folder else []
    if not found:
        where = folder or "$LAMMPS_SUSP_SOURCES, ../shared/sources or ./shared/sources"
        raise SetupError(
            f"no {what} source given and no {DEFAULT_ARCHIVES[what]} archive in "
            f"{where}: pass --{what}-source DIR|ARCHIVE"
        )
    return found[-1]


def custom_src_dir() -> Path:
    """The project's C++ sources: installed with the package, or the checkout's."""
    here = Path(__file__).resolve().parent
    for c in (here / "custom_src", here.parent / "custom_src"):
        if (c / "KOKKOS").is_dir():
            return c
    raise SetupError(
        f"the C++ sources of the styles (custom_src/) are not installed with "
        f"lammps-susp in {here}: reinstall it (pip install .)"
    )


# ---------------------------------------------------------------- inputs and their digest


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _sha256_tree(folder: Path, parts: tuple[str, ...]) -> str:
    """Digest of the files under folder/part for each part (paths and contents)."""
    h = hashlib.sha256()
    for part in parts:
        base = folder / part
        if not base.exists():
            continue
        for path in sorted(p for p in base.rglob("*") if p.is_file()):
            h.update(str(path.relative_to(folder)).encode())
            h.update(_sha256_file(path).encode())
    return h.hexdigest()


def source_digest(path: Path, parts: tuple[str, ...]) -> str:
    return _sha256_file(path) if path.is_file() else _sha256_tree(path, parts)


def _tool_version(cmd: list[str]) -> str:
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return "missing"
    return (out.stdout or out.stderr).strip().splitlines()[0] if (out.stdout or out.stderr) else ""


@dataclass
class Request:
    """What build() is asked for, with the defaults filled in."""

    backend: str
    arch: str | None
    lammps_source: Path
    kokkos_source: Path | None
    jobs: int
    prune: bool = True

    def digest(self, tools: dict) -> str:
        parts = {
            "backend": self.backend,
            "arch": self.arch,
            "prune": self.prune,
            "packages": PACKAGES,
            "keep": KEEP_STYLES,
            "lammps": source_digest(self.lammps_source, ("src", "cmake", "lib/kokkos")),
            "kokkos": (
                source_digest(
                    self.kokkos_source,
                    ("core", "containers", "algorithms", "simd", "cmake", "CMakeLists.txt"),
                )
                if self.kokkos_source
                else None
            ),
            "tools": tools,
            "python": platform.python_version(),
        }
        return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:16]


def cuda_root(nvcc: str | Path | None = None) -> Path | None:
    """The CUDA toolkit's folder (with lib64/libcudart.so*): $CUDA_HOME, $CUDA_PATH, the folder
    above nvcc's bin/ (nvcc may be a wrapper script elsewhere on PATH), /usr/local/cuda."""
    nvcc = nvcc or shutil.which("nvcc")
    candidates = [
        os.environ.get("CUDA_HOME"),
        os.environ.get("CUDA_PATH"),
        Path(nvcc).resolve().parent.parent if nvcc else None,
        "/usr/local/cuda",
    ]
    for c in candidates:
        if c and any((Path(c) / "lib64").glob("libcudart.so*")):
            return Path(c).resolve()
    return None


def _check_tools(backend: str) -> dict:
    """The tools a build needs, with their versions; SetupError naming what is missing."""
    missing = []
    cmake = shutil.which("cmake")
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if not cmake:
        missing.append("CMake (cmake >= 3.20; e.g. pip install cmake)")
    if not cxx:
        missing.append("a C++20 compiler (g++ >= 10 or clang++; set CXX)")
    mpicxx = environment.mpich_tool("mpicxx")
    if not mpicxx:
        missing.append("the mpich wheel's mpicxx (pip install mpich)")
    nvcc = None
    if backend == "cuda":
        nvcc = shutil.which("nvcc") or (
            Path(os.environ.get("CUDA_HOME", "/usr/local/cuda")) / "bin" / "nvcc"
        )
        if not Path(nvcc).exists():
            missing.append("nvcc of the CUDA toolkit (on PATH, or set CUDA_HOME)")
            nvcc = None
    if missing:
        raise SetupError("cannot build LAMMPS with KOKKOS: missing " + "; ".join(missing))
    tools: dict[str, Any] = {
        "cmake": _tool_version([str(cmake), "--version"]),
        "cxx": _tool_version([str(cxx), "--version"]),
        "mpich": environment.mpich_version(),
    }
    if nvcc:
        out = subprocess.run([str(nvcc), "--version"], capture_output=True, text=True).stdout
        tools["nvcc"] = next((ln for ln in out.splitlines() if "release" in ln), out.strip())
    tools["_paths"] = {
        "cmake": cmake,
        "cxx": cxx,
        "mpicxx": str(mpicxx),
        "nvcc": str(Path(nvcc).resolve()) if nvcc else None,
        "ninja": shutil.which("ninja"),
    }
    return tools


# ---------------------------------------------------------------- preparing the source


def _unpack(archive: Path, dest: Path) -> Path:
    """Unpack an archive into dest; returns the single top folder (or dest)."""
    try:
        with tarfile.open(archive) as tar:
            tar.extractall(dest, filter="data")
    except (tarfile.TarError, OSError) as err:
        raise SetupError(f"cannot unpack {archive}: {err}") from None
    tops = [p for p in dest.iterdir()]
    return tops[0] if len(tops) == 1 and tops[0].is_dir() else dest


def _copy_lammps_tree(src: Path, dest: Path) -> None:
    """The parts of a LAMMPS tree a build reads (not examples, potentials, docs)."""
    if not (src / "cmake" / "CMakeLists.txt").exists() or not (src / "src" / "KOKKOS").is_dir():
        raise SetupError(
            f"{src} is not a LAMMPS source tree with the KOKKOS package "
            f"(no cmake/CMakeLists.txt or src/KOKKOS)"
        )
    for part in ("cmake", "src", "python", "third_party", "lib/kokkos"):
        if (src / part).exists():
            shutil.copytree(
                src / part,
                dest / part,
                symlinks=True,
                ignore=shutil.ignore_patterns("*.o", "Obj_*", "__pycache__"),
            )
    for name in ("LICENSE", "README"):
        if (src / name).exists():
            shutil.copy2(src / name, dest / name)


def prepare_source(req: Request, dest: Path) -> None:
    """LAMMPS with Kokkos as lib/kokkos in dest, patched and pruned as needed."""
    with tempfile.TemporaryDirectory(dir=dest.parent) as tmp_name:
        tmp = Path(tmp_name)
        root = (
            _unpack(req.lammps_source, tmp / "lammps")
            if req.lammps_source.is_file()
            else req.lammps_source
        )
        _copy_lammps_tree(root, dest)
        if req.kokkos_source is not None:
            kroot = (
                _unpack(req.kokkos_source, tmp / "kokkos")
                if req.kokkos_source.is_file()
                else req.kokkos_source
            )
            if not (kroot / "core" / "src" / "Kokkos_Core.hpp").exists():
                raise SetupError(
                    f"{req.kokkos_source} is not a Kokkos source tree (no core/src/Kokkos_Core.hpp)"
                )
            if (dest / "lib" / "kokkos").exists():
                shutil.rmtree(dest / "lib" / "kokkos")
            shutil.copytree(kroot, dest / "lib" / "kokkos", symlinks=True)
    if not (dest / "lib" / "kokkos" / "core").is_dir():
        raise SetupError(
            f"no Kokkos source: {req.lammps_source} has no lib/kokkos; pass "
            f"--kokkos-source DIR|ARCHIVE"
        )
    patch_kokkos(dest)
    if req.prune:
        removed = prune_kokkos_styles(dest / "src" / "KOKKOS")
        log.info("pruned %d KOKKOS style files", len(removed))


def patch_kokkos(tree: Path) -> bool:
    """Give Kokkos 4's UnorderedMap the alias of Kokkos 5 that this LAMMPS uses; True when
    the patch was needed."""
    rel, anchor, line = MIRROR_PATCH
    uses_new_name = any(
        "host_mirror_type" in p.read_text(errors="replace")
        for p in (tree / "src" / "KOKKOS").glob("*.h")
    )
    path = tree / "lib" / "kokkos" / rel
    if not uses_new_name or not path.exists():
        return False
    text = path.read_text()
    if "using host_mirror_type" in text:
        return False
    if anchor not in text:
        raise SetupError(
            f"{path}: Kokkos lacks 'host_mirror_type', which this LAMMPS uses, and "
            f"the alias cannot be added (unexpected file): use Kokkos >= 5.0 or 4.7"
        )
    path.write_text(text.replace(anchor, anchor + line))
    return True


_INCLUDE = re.compile(r'#include\s+"([^"]+)"')


def prune_kokkos_styles(kokkos_dir: Path) -> list[str]:
    """Remove the KOKKOS style files not in KEEP_STYLES nor included by a kept file; returns
    the names removed. Files that are not styles (the package's core) always stay."""
    files = {p.name: p for p in kokkos_dir.iterdir() if p.suffix in (".h", ".cpp")}

    def is_style(name: str) -> bool:
        return name.startswith(STYLE_PREFIXES) and name.rsplit(".", 1)[0].endswith("_kokkos")

    keep = {n for n in files if not is_style(n)}
    keep |= {f"{s}_kokkos{ext}" for s in KEEP_STYLES for ext in (".h", ".cpp")} & files.keys()
    # npair styles are the package's neighbour machinery: all stay
    keep |= {n for n in files if n.startswith("npair_")}
    todo = list(keep)
    while todo:
        name = todo.pop()
        for inc in _INCLUDE.findall(files[name].read_text(errors="replace")):
            for cand in (inc, inc.replace(".h", ".cpp")):
                if cand in files and cand not in keep:
                    keep.add(cand)
                    todo.append(cand)
    removed = sorted(set(files) - keep)
    for name in removed:
        files[name].unlink()
    return removed


# ---------------------------------------------------------------- configure and build


def _cuda_driver_stub(folder: Path, cxx: str) -> Path:
    """A libcuda.so.1 defining the driver functions Kokkos calls, for linking on a machine
    without the NVIDIA driver; the real driver takes its place where the build runs (the stub
    is deleted once the build is linked, so that nothing finds it at run time)."""
    folder.mkdir(parents=True, exist_ok=True)
    src = folder / "cuda_stub.c"
    names = [
        "cuStreamGetCtx",
        "cuCtxPushCurrent",
        "cuCtxGetDevice",
        "cuCtxPopCurrent",
        "cuGetProcAddress",
        "cuDriverGetVersion",
        "cuInit",
    ]
    body = "".join(
        f"int {n}(void) {{ return 999; }}\nint {n}_v2(void) {{ return 999; }}\n" for n in names
    )
    src.write_text("/* link-time stand-in for libcuda.so.1; never loaded at run time */\n" + body)
    lib = folder / "libcuda.so"
    cc = shutil.which("cc") or shutil.which("gcc") or cxx
    subprocess.run(
        [cc, "-shared", "-fPIC", "-Wl,-soname,libcuda.so.1", "-x", "c", str(src), "-o", str(lib)],
        check=True,
        capture_output=True,
    )
    # the linker looks for the soname when it links lmp against liblammps (-rpath-link)
    shutil.copy2(lib, folder / "libcuda.so.1")
    return lib


def cmake_options(req: Request, source: Path, tools: dict, stub: Path | None) -> list[str]:
    paths = tools["_paths"]
    opts = [f"-DPKG_{p}=on" for p in PACKAGES] + [
        "-DBUILD_MPI=on",
        f"-DMPI_CXX_COMPILER={paths['mpicxx']}",
        "-DBUILD_SHARED_LIBS=on",
        "-DCMAKE_BUILD_TYPE=Release",
        "-DBUILD_OMP=on",
        "-DCMAKE_EXPORT_COMPILE_COMMANDS=on",
        "-DKokkos_ENABLE_SERIAL=on",
        "-DKokkos_ENABLE_DEPRECATION_WARNINGS=off",
        "-DCMAKE_CXX_STANDARD=20",
    ]
    if req.backend == "openmp":
        opts += ["-DKokkos_ENABLE_OPENMP=on", f"-DCMAKE_CXX_COMPILER={paths['cxx']}"]
    else:
        root = cuda_root(paths["nvcc"])
        opts += [
            "-DKokkos_ENABLE_CUDA=on",
            f"-DKokkos_ARCH_{req.arch}=on",
            f"-DCMAKE_CXX_COMPILER={source / 'lib/kokkos/bin/nvcc_wrapper'}",
        ]
        if root is not None:
            opts.append(f"-DCUDAToolkit_ROOT={root}")
        if stub is not None:
            # -rpath-link: found at link time, not recorded in the binaries
            link = f"-Wl,-rpath-link,{stub.parent}"
            opts += [
                f"-DCUDA_cuda_driver_LIBRARY={stub}",
                f"-DCMAKE_EXE_LINKER_FLAGS={link}",
                f"-DCMAKE_SHARED_LINKER_FLAGS={link}",
            ]
    if paths.get("ninja"):
        opts += ["-G", "Ninja"]
    return opts


class _ProgressLog:
    """Writes a command's output to the build log and shows its [k/N] steps."""

    STEP = re.compile(r"^\[(\d+)/(\d+)\]")

    def __init__(self, log_path: Path, label: str, show: bool):
        self.log_path, self.label = log_path, label
        self.bar: Any = None  # a tqdm bar once the build shows one
        self.show = show
        self.last_tenth = -1

    def run(self, cmd: list[str], env: dict, cwd: Path | None = None) -> int:
        with open(self.log_path, "a", encoding="utf-8", errors="replace") as logf:
            logf.write(f"\n$ {shlex.join(cmd)}\n")
            logf.flush()
            proc = subprocess.Popen(
                cmd,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                env=env,
                cwd=cwd,
                text=True,
                errors="replace",
            )
            assert proc.stdout is not None
            for line in proc.stdout:
                logf.write(line)
                logf.flush()  # the log can be followed while the build runs
                m = self.STEP.match(line)
                if m:
                    self._step(int(m.group(1)), int(m.group(2)))
            code = proc.wait()
        self.close()
        return code

    def _step(self, k: int, n: int) -> None:
        if not self.show or n < 10:  # CMake's own checks before the build proper
            return
        if sys.stderr.isatty():
            if self.bar is None:
                from tqdm import tqdm

                self.bar = tqdm(
                    total=n, desc=self.label, unit=" step", file=sys.stderr, dynamic_ncols=True
                )
            self.bar.total = n
            self.bar.n = k
            self.bar.refresh()
        else:
            tenth = 10 * k // n
            if tenth != self.last_tenth:
                self.last_tenth = tenth
                log.info("%s: %d/%d steps (%d %%)", self.label, k, n, 100 * k // n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


_ERROR_LINE = re.compile(r"\berror:|\bError:|CMake Error|undefined reference|fatal error")


def _fail(what: str, log_path: Path) -> SetupError:
    """The failure with the first error line the tools printed since the last command."""
    text = log_path.read_text(errors="replace") if log_path.exists() else ""
    lines = text[text.rfind("\n$ ") :].splitlines() if "\n$ " in text else text.splitlines()
    failed = next((k for k, ln in enumerate(lines) if ln.startswith("FAILED:")), 0)
    errs = [ln for ln in lines[failed:] if _ERROR_LINE.search(ln)]
    hint = (errs[0] if errs else (lines[-1] if lines else "")).strip()
    return SetupError(f"{what} failed: {hint[:300]} (full log: {log_path})")


def _build_env(tools: dict) -> dict:
    env = dict(os.environ)
    nvcc = tools["_paths"].get("nvcc")
    if nvcc:
        env["PATH"] = str(Path(nvcc).parent) + os.pathsep + env.get("PATH", "")
        env.setdefault("NVCC_WRAPPER_DEFAULT_COMPILER", tools["_paths"]["cxx"])
    lib = environment.mpi_library()
    if lib is not None:  # lmp links to the mpich wheel's libmpi
        env["LD_LIBRARY_PATH"] = os.pathsep.join(
            [str(lib.parent)] + [p for p in env.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p]
        )
    return env


def _lammps_version(source: Path) -> str:
    text = (
        (source / "src" / "version.h").read_text(errors="replace")
        if (source / "src" / "version.h").exists()
        else ""
    )
    m = re.search(r'LAMMPS_VERSION\s+"([^"]+)"', text)
    return m.group(1) if m else "unknown"


def _resolve(
    backend: str,
    arch: str | None,
    lammps_source: str | Path | None,
    kokkos_source: str | Path | None,
    jobs: int | None,
    prune: bool,
) -> tuple[Request, dict, str, Path]:
    """The request with its defaults, the tools, the inputs' digest and the build's folder."""
    if backend not in BACKENDS:
        raise SetupError(f"unknown KOKKOS backend {backend!r} (allowed: {', '.join(BACKENDS)})")
    if backend == "cuda":
        arch = (arch or "HOPPER90").upper()
        if not re.fullmatch(r"[A-Z]+[0-9]+[A-Z]?", arch):
            raise SetupError(
                f"--arch must be a Kokkos GPU architecture such as HOPPER90, "
                f"AMPERE80 or ADA89, got {arch!r}"
            )
    elif arch:
        raise SetupError("--arch is for --kokkos cuda (the OpenMP build runs on any x86-64 CPU)")
    lsrc = (
        Path(lammps_source).expanduser().resolve() if lammps_source else _default_source("lammps")
    )
    if not lsrc.exists():
        raise SetupError(f"LAMMPS source {lsrc} does not exist")
    if kokkos_source:
        ksrc: Path | None = Path(kokkos_source).expanduser().resolve()
    elif lammps_source and lsrc.is_dir() and (lsrc / "lib" / "kokkos" / "core").is_dir():
        ksrc = None  # the tree's own Kokkos
    else:
        ksrc = _default_source("kokkos")
    if ksrc is not None and not ksrc.exists():
        raise SetupError(f"Kokkos source {ksrc} does not exist")
    req = Request(backend, arch, lsrc, ksrc, jobs or os.cpu_count() or 1, prune)
    tools = _check_tools(backend)
    key = req.digest({k: v for k, v in tools.items() if k != "_paths"})
    return req, tools, key, cache_root() / f"kokkos-{backend}-{key}"


def cached_build(
    backend: str,
    *,
    arch: str | None = None,
    lammps_source: Path | None = None,
    kokkos_source: Path | None = None,
    prune: bool = True,
) -> Build | None:
    """The finished build of these inputs in the cache, or None (nothing is built)."""
    _req, _tools, _key, folder = _resolve(backend, arch, lammps_source, kokkos_source, None, prune)
    record = folder / RECORD
    if not record.exists():
        return None
    found = Build.from_json(json.loads(record.read_text()))
    return found if found.library.exists() else None


def build(
    backend: str,
    *,
    arch: str | None = None,
    lammps_source: str | Path | None = None,
    kokkos_source: str | Path | None = None,
    jobs: int | None = None,
    prune: bool = True,
    progress: bool = True,
    plugin_only: bool = False,
) -> Build:
    """Build (or find in the cache) LAMMPS with KOKKOS for ``backend`` ('openmp' or 'cuda',
    with the Kokkos ``arch`` such as 'HOPPER90') and the project's plugin; returns the build.

    Raises SetupError naming what is missing or what failed (with the log's path)."""
    req, tools, key, folder = _resolve(backend, arch, lammps_source, kokkos_source, jobs, prune)
    arch = req.arch
    lsrc, ksrc = req.lammps_source, req.kokkos_source
    record = folder / RECORD
    if record.exists() and not plugin_only:
        found = Build.from_json(json.loads(record.read_text()))
        if found.library.exists():
            found = _ensure_plugin(found, tools, progress)
            return found
    if plugin_only:
        if not record.exists():
            raise SetupError(f"no finished build in {folder} to add the plugin to")
        return _ensure_plugin(
            Build.from_json(json.loads(record.read_text())), tools, progress, force=True
        )

    folder.mkdir(parents=True, exist_ok=True)
    log_path = folder / "build.log"
    log_path.write_text(
        f"lammps-susp build-lammps --kokkos {backend}: {time.strftime('%Y-%m-%d %H:%M:%S')}\n"
    )
    seconds: dict = {}
    source, build_dir = folder / "source", folder / "build"
    t0 = time.perf_counter()
    if not (source / ".prepared").exists():
        if source.exists():
            shutil.rmtree(source)
        source.mkdir()
        try:
            prepare_source(req, source)
        except SetupError:
            shutil.rmtree(folder)  # not a source that builds: leave no folder behind
            raise
        (source / ".prepared").write_text(key)
    seconds["source"] = round(time.perf_counter() - t0, 1)
    stub = (
        _cuda_driver_stub(folder / "cuda-stub", tools["_paths"]["cxx"])
        if backend == "cuda" and not _has_cuda_driver()
        else None
    )
    env = _build_env(tools)
    runner = _ProgressLog(log_path, f"LAMMPS {backend}", progress)
    t0 = time.perf_counter()
    cmd = ["cmake", "-S", str(source / "cmake"), "-B", str(build_dir)] + cmake_options(
        req, source, tools, stub
    )
    if runner.run(cmd, env) != 0:
        raise _fail("configuring LAMMPS (cmake)", log_path)
    seconds["configure"] = round(time.perf_counter() - t0, 1)
    t0 = time.perf_counter()
    if runner.run(["cmake", "--build", str(build_dir), "--parallel", str(req.jobs)], env) != 0:
        raise _fail("building LAMMPS", log_path)
    seconds["compile"] = round(time.perf_counter() - t0, 1)
    if stub is not None:
        shutil.rmtree(stub.parent)
    library = build_dir / "liblammps.so"
    python_dir = folder / "python"
    if python_dir.exists():
        shutil.rmtree(python_dir)
    shutil.copytree(
        source / "python" / "lammps",
        python_dir / "lammps",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    shutil.copy2(library, python_dir / "lammps" / library.name)
    devices = _kokkos_devices(build_dir)
    result = Build(
        folder=folder,
        backend=backend,
        arch=arch,
        lammps_version=_lammps_version(source),
        lmp=build_dir / "lmp",
        library=python_dir / "lammps" / library.name,
        python_dir=python_dir,
        plugin=folder / "plugin" / PLUGIN_NAME,
        kokkos_devices=devices,
        seconds=seconds,
        inputs={
            "lammps_source": str(lsrc),
            "kokkos_source": str(ksrc) if ksrc else None,
            "key": key,
            "tools": {k: v for k, v in tools.items() if k != "_paths"},
            "jobs": req.jobs,
            "prune": prune,
            "date": time.strftime("%Y-%m-%d"),
            "machine": platform.node(),
        },
    )
    result = _ensure_plugin(result, tools, progress, force=True)
    record.write_text(json.dumps(result.to_json(), indent=2))
    return result


def _has_cuda_driver() -> bool:
    import ctypes.util

    return ctypes.util.find_library("cuda") is not None


def _kokkos_devices(build_dir: Path) -> str:
    cache = build_dir / "CMakeCache.txt"
    text = cache.read_text(errors="replace") if cache.exists() else ""
    devs = [
        d
        for d in ("CUDA", "OPENMP", "SERIAL")
        if re.search(rf"^Kokkos_ENABLE_{d}:BOOL=(ON|on|1|TRUE)", text, re.M)
    ]
    return ",".join(devs)


# ---------------------------------------------------------------- the plugin


def _plugin_sources() -> tuple[list[Path], list[Path], Path]:
    src = custom_src_dir()
    cpu = sorted(p for p in src.glob("*.cpp") if p.name != "susp_plugin.cpp")
    kk = sorted((src / "KOKKOS").glob("*.cpp"))
    return cpu, kk, src


def _plugin_digest(src: Path, flags: str) -> str:
    h = hashlib.sha256(flags.encode())
    for p in sorted(list(src.glob("*.[ch]*")) + list((src / "KOKKOS").glob("*.[ch]*"))):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _kokkos_compile_command(build_dir: Path) -> list[str]:
    """The compiler command of LAMMPS's KOKKOS/kokkos.cpp, as the build ran it."""
    db = build_dir / "compile_commands.json"
    try:
        entries = json.loads(db.read_text())
    except (OSError, ValueError) as err:
        raise SetupError(f"cannot read {db}: {err}: rebuild LAMMPS") from None
    for e in entries:
        if e["file"].endswith("/KOKKOS/kokkos.cpp"):
            return shlex.split(e["command"]) if "command" in e else list(e["arguments"])
    raise SetupError(f"{db} has no KOKKOS/kokkos.cpp: not a KOKKOS build")


def _split_command(cmd: list[str]) -> tuple[list[str], list[str]]:
    """(compiler and flags without -o/-c and their files, the -D/-I/-isystem flags alone)"""
    flags, defs, skip = [], [], False
    for i, a in enumerate(cmd):
        if skip:
            skip = False
            continue
        if a in ("-o", "-c", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-MD", "-MMD"):
            continue
        flags.append(a)
        if a.startswith(("-D", "-I")):
            defs.append(a)
        elif a == "-isystem" and i + 1 < len(cmd):
            defs += [a, cmd[i + 1]]
    return flags, defs


def _ensure_plugin(b: Build, tools: dict, progress: bool, force: bool = False) -> Build:
    """Build the plugin when custom_src/ changed since (or it is missing)."""
    build_dir = b.folder / "build"
    command = _kokkos_compile_command(build_dir)
    cpu, kk, src = _plugin_sources()
    digest = _plugin_digest(src, " ".join(command))
    stamp = b.plugin.parent / "plugin.json"
    if (
        not force
        and b.plugin.exists()
        and stamp.exists()
        and json.loads(stamp.read_text()).get("digest") == digest
    ):
        return b
    out = b.plugin.parent
    out.mkdir(parents=True, exist_ok=True)
    flags, defs = _split_command(command)
    ours = [
        "-DLMP_PLUGIN",
        f'-DSUSP_LAMMPS_VERSION="{b.lammps_version}"',
        f"-I{src}",
        f"-I{src / 'KOKKOS'}",
    ]
    cxx = tools["_paths"]["cxx"]
    objs = out / "obj"
    objs.mkdir(exist_ok=True)
    jobs: list[list[str]] = []
    for p in cpu:  # the CPU styles: plain host compiler, the build's defines and includes
        jobs.append(
            [
                cxx,
                "-std=c++20",
                "-O3",
                "-fPIC",
                "-fopenmp",
                "-fno-math-errno",
                *defs,
                *ours,
                "-c",
                str(p),
                "-o",
                str(objs / (p.stem + ".o")),
            ]
        )
    for p in kk:  # the KOKKOS styles: exactly LAMMPS's own KOKKOS command
        jobs.append([*flags, *ours, "-c", str(p), "-o", str(objs / (p.stem + ".o"))])
    log_path = b.folder / "build.log"
    t0 = time.perf_counter()
    _run_parallel(jobs, log_path, os.cpu_count() or 1, progress, _build_env(tools), build_dir)
    link = [
        flags[0],
        "-shared",
        "-o",
        str(b.plugin),
        *[str(objs / (p.stem + ".o")) for p in cpu + kk],
        "-fopenmp",
    ]
    with open(log_path, "a") as logf:
        logf.write(f"\n$ {shlex.join(link)}\n")
        proc = subprocess.run(link, stdout=logf, stderr=subprocess.STDOUT, env=_build_env(tools))
    if proc.returncode != 0:
        raise _fail("linking the plugin", log_path)
    shutil.rmtree(objs)
    stamp.write_text(json.dumps({"digest": digest, "seconds": round(time.perf_counter() - t0, 1)}))
    return b


def _run_parallel(
    jobs: list[list[str]], log_path: Path, n: int, progress: bool, env: dict, cwd: Path
) -> None:
    """Run compiler commands n at a time; SetupError at the first failure."""
    running: list[tuple[subprocess.Popen, list[str], Any]] = []
    done = 0
    pending = list(jobs)
    failed = None
    with open(log_path, "a", encoding="utf-8", errors="replace") as logf:
        while (pending or running) and failed is None:
            while pending and len(running) < n:
                cmd = pending.pop(0)
                tmp = tempfile.TemporaryFile(mode="w+")
                running.append(
                    (
                        subprocess.Popen(
                            cmd, stdout=tmp, stderr=subprocess.STDOUT, env=env, cwd=cwd
                        ),
                        cmd,
                        tmp,
                    )
                )
            for item in list(running):
                proc, cmd, tmp = item
                if proc.poll() is None:
                    continue
                running.remove(item)
                tmp.seek(0)
                logf.write(f"\n$ {shlex.join(cmd)}\n{tmp.read()}")
                tmp.close()
                done += 1
                if progress:
                    log.info("plugin: %d/%d files", done, len(jobs))
                if proc.returncode != 0:
                    failed = cmd
            time.sleep(0.2)
        for proc, _cmd, tmp in running:
            proc.wait()
            tmp.close()
    if failed is not None:
        raise _fail(f"compiling {Path(failed[-3]).name}", log_path)


# ---------------------------------------------------------------- finding a build


def find_builds(backend: str | None = None) -> list[Build]:
    """Finished builds in the cache, newest first."""
    root = cache_root()
    found = []
    for record in root.glob("kokkos-*/" + RECORD) if root.exists() else []:
        try:
            b = Build.from_json(json.loads(record.read_text()))
        except (OSError, ValueError, TypeError):
            continue
        if (backend is None or b.backend == backend) and b.library.exists() and b.plugin.exists():
            found.append((record.stat().st_mtime, b))
    return [b for _, b in sorted(found, key=lambda t: -t[0])]


def find_build(folder: str | Path | None = None, backend: str | None = None) -> Build:
    """The build to run on: the one in ``folder`` (or $LAMMPS_SUSP_KOKKOS_BUILD), else the
    newest of the cache for ``backend``; SetupError saying how to make one."""
    folder = folder or os.environ.get("LAMMPS_SUSP_KOKKOS_BUILD")
    if folder:
        record = Path(folder) / RECORD
        if not record.exists():
            raise SetupError(f"{folder} holds no KOKKOS build (no {RECORD})")
        return Build.from_json(json.loads(record.read_text()))
    builds = find_builds(backend)
    if not builds:
        what = f"--kokkos {backend}" if backend else "--kokkos openmp (or cuda)"
        raise SetupError(
            f"no KOKKOS build of LAMMPS in {cache_root()}: make one with "
            f"'lammps-susp build-lammps {what}'"
        )
    return builds[0]
