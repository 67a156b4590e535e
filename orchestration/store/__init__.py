"""Where a run's files go: staged writes, the run folder and its lock, the CSV recorder.

* :mod:`.files`: a file appears under its name only when it is whole (staged, synced, renamed);
* :mod:`.folder`: one run per folder (:class:`RunFolder`), results CSV written and read back;
* :mod:`.recorder`: the rows of a running master streamed into the folder (:class:`Recorder`).
"""
from orchestration.store.files import (
    TEMPORARY_GLOB,
    commit,
    commit_all,
    discard,
    remove_temporaries,
    stage_bytes,
    stage_text,
    staged_file,
    staged_path,
    write_bytes,
    write_text,
)
from orchestration.store.folder import (
    ERROR,
    LOCK,
    METRICS,
    PARTIAL,
    PARTIAL_FIGURE_PREFIX,
    RESULTS,
    CsvSink,
    RunFolder,
    commit_file,
    read_csv,
    write_csv,
    write_json,
)
from orchestration.store.recorder import Recorder, output_every, parse_record, recorded_columns

__all__ = [
    # staged writes
    "staged_path", "stage_text", "stage_bytes", "staged_file", "commit", "commit_all", "write_text", "write_bytes",
    "discard", "remove_temporaries", "TEMPORARY_GLOB",
    # the run folder
    "RunFolder", "commit_file", "write_csv", "write_json", "read_csv", "CsvSink", "RESULTS", "METRICS", "PARTIAL",
    "ERROR", "LOCK", "PARTIAL_FIGURE_PREFIX",
    # the recorder
    "Recorder", "parse_record", "recorded_columns", "output_every",
]
