// The HDF5 run archive of a study (layout in docs/archive.md): root provenance attributes,
// /motions/<id> captured motions stored once, /runs/<run-id> one group per RunRecord.
// Crash safety without a journal: every finished run is committed as its own small HDF5 file in
// ARCHIVE.runs/ (temporary name, fsync, rename, fsync of the folder), so a kill at any moment loses
// at most the runs in flight; merge_archive() consolidates folders into the single archive file,
// again through a temporary file and rename. ArchiveWriter is the one writer: worker threads hand
// it finished records through a bounded queue and never touch HDF5.
// This header includes the archive's parts: provenance (archive/archive_provenance.hpp), the layout of
// runs and motions (archive/archive_layout.hpp), commits to ARCHIVE.runs/ (archive/archive_commit.hpp),
// consolidation (archive/archive_merge.hpp), the reader and the writer.
#pragma once

#include <synergy/archive/archive_commit.hpp>
#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/archive_lock.hpp>
#include <synergy/archive/archive_merge.hpp>
#include <synergy/archive/archive_provenance.hpp>
#include <synergy/archive/archive_reader.hpp>
#include <synergy/archive/archive_writer.hpp>
