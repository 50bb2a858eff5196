"""The benchmark machinery under its former name, for modules not yet moved to the split.

New code imports from the modules by job: ``benchmarks._timing`` (configuration, cases, the
timing protocol), ``benchmarks._machine`` (CPU load, CPU model, versions, malloc tuning) and
``benchmarks._report`` (rows, paired ratios, tables, JSON, the baseline). The names below are
the same objects.
"""

from benchmarks._machine import device_info as device_info
from benchmarks._machine import tune_malloc as tune_malloc
from benchmarks._report import KEY_FIELDS as KEY_FIELDS
from benchmarks._report import ROW_KEYS as ROW_KEYS
from benchmarks._report import Row as Row
from benchmarks._report import derive_best as derive_best
from benchmarks._report import format_device as format_device
from benchmarks._report import format_table as format_table
from benchmarks._report import largest_n as largest_n
from benchmarks._report import make_row as make_row
from benchmarks._report import max_abs_error as max_abs_error
from benchmarks._report import merge_rows as merge_rows
from benchmarks._report import paired_ratio as paired_ratio
from benchmarks._report import read_json as read_json
from benchmarks._report import row_key as row_key
from benchmarks._report import write_json as write_json
from benchmarks._timing import BUSY_WARNING as BUSY_WARNING
from benchmarks._timing import REJECT_BLOCK as REJECT_BLOCK
from benchmarks._timing import Case as Case
from benchmarks._timing import Config as Config
from benchmarks._timing import Timing as Timing
from benchmarks._timing import other_load as other_load
from benchmarks._timing import time_cases as time_cases
from benchmarks._timing import wait_idle as wait_idle
