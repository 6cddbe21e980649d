"""The installed version of nldyn (recorded in every output's metadata)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("nldyn")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
