# The seam (sample_source.h) and its libiio implementation; filled in by the
# libiio source work.
