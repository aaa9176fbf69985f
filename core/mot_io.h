#pragma once
// MOTChallenge text formats: gt/gt.txt, det/det.txt, tracker output, seqinfo.ini, metadata.csv,
// and the sequence's event truth events.csv.
// Readers are strict: a malformed line throws InputError naming the file and the line.
#include <iosfwd>
#include <string>
#include <vector>

#include "core/types.h"

namespace skytrack {

// Text helpers every reader of these comma-separated files shares: Trim strips spaces, tabs and
// line ends at both ends; SplitFields splits at `sep` and trims each field (an empty line is one
// empty field).
std::string Trim(const std::string& s);
std::vector<std::string> SplitFields(const std::string& line, char sep);

// Column counts accepted (MOT15 files carry 10 columns, MOT16/17 gt carries 9):
//   gt:     9 or 10   frame,id,x,y,w,h,consider,class,visibility   (MOT16/17)
//                     frame,id,x,y,w,h,consider,wx,wy,wz           (MOT15: class 1, visibility 1)
//   det:    7 to 10   frame,-1,x,y,w,h,score[,class[,-1,-1]]   (class defaults to 1)
//   tracks: 6 to 10   frame,id,x,y,w,h[,conf[,class,...]]      (conf defaults to 1; class: a
//                     whole number >= 1 in column 8, anything else there is "no class", -1)
// Every line: frame >= 1 integer, id integer, x,y,w,h finite numbers with w,h >= 0.
// Blank lines are skipped. Rows are returned in file order. Every row must end with a newline:
// a last line without one is an error ("the file looks cut part-way"), so a file cut inside a
// row is never read as a valid shorter one. (A file cut exactly at a row boundary cannot be told
// apart from a shorter file; the writers rename complete files into place and a sequence's
// seqinfo.ini is written last, see docs/outputs.md.) A path naming a folder is an error.
std::vector<GroundTruthBox> ReadGroundTruth(const std::string& path);
std::vector<Detection> ReadDetections(const std::string& path);
std::vector<TrackBox> ReadTracks(const std::string& path);

// Same, from a stream; `name` is used in error messages.
std::vector<GroundTruthBox> ParseGroundTruth(std::istream& in, const std::string& name);
std::vector<Detection> ParseDetections(std::istream& in, const std::string& name);
std::vector<TrackBox> ParseTracks(std::istream& in, const std::string& name);

// Writers emit the canonical column layouts of docs/sequence.md with enough digits to round-trip.
// The path writers write the file whole or not at all (core/file_io.h WriteFileAtomically) and
// throw InputError naming the file when it cannot be written.
void WriteGroundTruth(const std::string& path, const std::vector<GroundTruthBox>& rows);
void WriteDetections(const std::string& path, const std::vector<Detection>& rows);
void WriteTracks(const std::string& path, const std::vector<TrackBox>& rows);
void WriteGroundTruth(std::ostream& out, const std::vector<GroundTruthBox>& rows);
void WriteDetections(std::ostream& out, const std::vector<Detection>& rows);
void WriteTracks(std::ostream& out, const std::vector<TrackBox>& rows);

// Upper bounds of seqinfo.ini: seqLength at most 1,000,000 frames (9 h at 30 frames/s; the
// longest MOTChallenge sequence has 3,315), image sides at most 65,535 px (the JPEG limit).
// Readers size nothing by seqLength before the rows that need it are read.
inline constexpr int kMaxSequenceFrames = 1000000;
inline constexpr int kMaxImageSidePx = 65535;

// seqinfo.ini ([Sequence] section; keys name, frameRate, seqLength, imWidth, imHeight, imDir,
// imExt). Missing required keys, non-numeric values, non-integer or out-of-range seqLength,
// imWidth, imHeight are errors naming file, line, key, value and rule.
SequenceInfo ReadSequenceInfo(const std::string& path);
void WriteSequenceInfo(const std::string& path, const SequenceInfo& info);

// metadata.csv: header row of column names (frame first, then the FrameMetadata fields in
// declaration order), one row per frame, each ending with a newline. precision_time_stamp_us is
// an integer with |value| <= 2^53.
// A row whose every field after the time stamp is "nan" is a frame without metadata (an imported
// recording with no KLV packet near that frame, media/stanag4609.h): read as NaN, and
// IsFrameWithoutMetadata says so (the tracker's reader then gives that frame no metadata).
std::vector<FrameMetadata> ReadMetadata(const std::string& path);
bool IsFrameWithoutMetadata(const FrameMetadata& m);
// Such a row for `frame` (every field NaN, time stamp 0).
FrameMetadata FrameWithoutMetadata(int frame);
void WriteMetadata(const std::string& path, const std::vector<FrameMetadata>& rows);
// The header line of metadata.csv, without newline.
std::string MetadataHeader();

// events.csv (docs/sequence.md "events.csv"): the header row EventsHeader(), then one row per
// event: kind,first_frame,last_frame,entities,params with `entities` the gt ids joined by ';'
// (empty: all) and `params` key=value pairs joined by ';' (empty: none). Keys are lowercase
// letters, digits and '_'; values are non-empty and hold no ',', ';', '=' or white space.
// The writer emits the rows in the given order (sort them with EventRecordLess first) and checks
// the rows (a violation is a programming error: std::invalid_argument). The reader is strict
// like the others: header, column count, kind name, frames >= 1 with first <= last, ids >= 1
// increasing, params well-formed and each key once; every row must end with a newline.
std::string EventsHeader();
void WriteEvents(const std::string& path, const std::vector<EventRecord>& rows);
void WriteEvents(std::ostream& out, const std::vector<EventRecord>& rows);
std::vector<EventRecord> ReadEvents(const std::string& path);
std::vector<EventRecord> ParseEvents(std::istream& in, const std::string& name);

// Formats a double with the shortest representation that parses back to the same value.
std::string FormatNumber(double v);

}  // namespace skytrack
