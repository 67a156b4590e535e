"""Where a run's files go: staged writes, the run folder and its lock, the CSV recorder.

* :mod:`.files`: a file appears under its name only when it is whole (staged, synced, renamed);
* :mod:`.folder`: one run per folder (:class:`RunFolder`), results CSV written and read back;
* :mod:`.recorder`: the rows of a running master streamed into the folder (:class:`Recorder`);
* :mod:`.extremes`: the copy of a run kept for its figures, every block's extremes in it;
* :mod:`.identity`: the configuration a folder holds, and its hash (:class:`RunIdentity`);
* :mod:`.grid`: the CSV's time column, each row's grid point as short as it is exact.
"""
from orchestration.store import files, folder
from orchestration.store.files import *  # noqa: F403  (the names of files.__all__)
from orchestration.store.folder import *  # noqa: F403  (the names of folder.__all__)
from orchestration.store.identity import RunIdentity
from orchestration.store.recorder import Recorder, output_every, parse_record, recorded_columns

__all__ = [*files.__all__, *folder.__all__, "Recorder", "parse_record", "recorded_columns", "output_every",
           "RunIdentity"]
