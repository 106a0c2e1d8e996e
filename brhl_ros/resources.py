"""Where the package's installed files are: share/brhl_ros (urdf/, config/) and the data tables."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

PACKAGE = "brhl_ros"


def share_dir() -> Path:
    """The package's share directory (``<prefix>/share/brhl_ros``), via the ament index.

    Falls back to the source tree when brhl_ros runs from a checkout that was not installed.
    """
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            return Path(get_package_share_directory(PACKAGE))
        except PackageNotFoundError:
            pass
    except ImportError:  # no ament_index_python: a pure-model use of the package
        pass
    return Path(__file__).resolve().parent.parent


def share_file(*parts: str) -> Path:
    """A file under the share directory, e.g. ``share_file("urdf", "brhl_leg.urdf")``."""
    return share_dir().joinpath(*parts)


def data_file(name: str) -> Path:
    """A reference-data table shipped inside the package (``brhl_ros/data/<name>``)."""
    return Path(str(resources.files(PACKAGE).joinpath("data", name)))
