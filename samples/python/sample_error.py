# SPDX-License-Identifier: Apache-2.0
"""The exception of the sample's modules: a user error (a bad flag, file or frame), which the
sample prints as "error: MESSAGE" and exits with 1 (samples/python/stereo_dt_match.py)."""


class SampleError(Exception):
    """A user error; its message says what is wrong and what is expected."""
