// The metrics reproduce TrackEval / py-motmetrics on the reference sequences (EXPECTED.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/mot_io.h"
#include "eval/evaluate.h"

namespace skytrack::eval {
namespace {

// The two TUD sequences vendored with their provenance (tests/eval/data/mot_reference/README.md).
const std::string kRefDir = std::string(SKYTRACK_SOURCE_DIR) + "/tests/eval/data/mot_reference";

// Relative tolerance 1e-9 (at least 9 significant digits).
void ExpectRel(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, 1e-9 * std::fabs(expected)) << what;
}

struct Expected {
  double hota, det_a, ass_a, det_re, det_pr, ass_re, ass_pr, loc_a, mota, motp, moda;
  long tp, fn, fp, idsw, frag, mt, pt, ml;
  double idf1, idp, idr;
  long idtp, idfn, idfp;
};

// Values copied from tests/eval/data/mot_reference/EXPECTED.md.
const Expected kCampus{0.3913974378451139, 0.418047030142763,  0.36912068120832836,
                       0.4415774813077262, 0.7140825035561879, 0.38322491394349667,
                       0.754049776587294,  0.770052227022172,  0.5264623955431755,
                       0.7227989153605385, 0.5459610027855153, 209, 150, 13, 7, 7, 1, 6, 1,
                       0.5576592082616179, 0.7297297297297297, 0.45125348189415043, 162, 197, 60};
const Expected kStadtmitte{0.3978490169927877, 0.3922675723693166, 0.4088407518112996,
                           0.4131305773083227, 0.6376220926147144, 0.4492190092628564,
                           0.6312033236759915, 0.737521177178062,  0.5640138408304498,
                           0.6540957044559912, 0.5700692041522492, 704, 452, 45, 7, 6, 5, 4, 1,
                           0.6446194225721785, 0.8197596795727636, 0.5311418685121108, 614, 542, 135};
const Expected kOverall{0.3999570912884786, 0.3976832912424188, 0.4124495298453543,
                        0.41987146083029353, 0.65510325762914,  0.45066464751205776,
                        0.6922105014510623, 0.7324802580659768, 0.5551155115511551,
                        0.6698229455064297, 0.5643564356435643, 913, 602, 58, 14, 13, 6, 10, 2,
                        0.6242960579243765, 0.7991761071060762, 0.5122112211221123, 776, 739, 195};

void ExpectMatches(const SequenceMetrics& m, const Expected& e) {
  SCOPED_TRACE(m.name);
  ExpectRel(m.hota.HOTA(), e.hota, "HOTA");
  ExpectRel(m.hota.DetA(), e.det_a, "DetA");
  ExpectRel(m.hota.AssA(), e.ass_a, "AssA");
  ExpectRel(m.hota.DetRe(), e.det_re, "DetRe");
  ExpectRel(m.hota.DetPr(), e.det_pr, "DetPr");
  ExpectRel(m.hota.AssRe(), e.ass_re, "AssRe");
  ExpectRel(m.hota.AssPr(), e.ass_pr, "AssPr");
  ExpectRel(m.hota.LocA(), e.loc_a, "LocA");
  ExpectRel(m.clear.mota, e.mota, "MOTA");
  ExpectRel(m.clear.motp, e.motp, "MOTP");
  ExpectRel(m.clear.moda, e.moda, "MODA");
  EXPECT_EQ(m.clear.tp, e.tp);
  EXPECT_EQ(m.clear.fn, e.fn);
  EXPECT_EQ(m.clear.fp, e.fp);
  EXPECT_EQ(m.clear.idsw, e.idsw);
  EXPECT_EQ(m.clear.frag, e.frag);
  EXPECT_EQ(m.clear.mt, e.mt);
  EXPECT_EQ(m.clear.pt, e.pt);
  EXPECT_EQ(m.clear.ml, e.ml);
  ExpectRel(m.identity.idf1, e.idf1, "IDF1");
  ExpectRel(m.identity.idp, e.idp, "IDP");
  ExpectRel(m.identity.idr, e.idr, "IDR");
  EXPECT_EQ(m.identity.idtp, e.idtp);
  EXPECT_EQ(m.identity.idfn, e.idfn);
  EXPECT_EQ(m.identity.idfp, e.idfp);
}

class ReferenceSequences : public ::testing::Test {
 protected:
  static SequenceMetrics Load(const std::string& seq) {
    SequenceInput in;
    in.name = seq;
    in.gt_source = kRefDir + "/" + seq + "/gt.txt";
    in.tracks_source = kRefDir + "/" + seq + "/test.txt";
    in.gt = ReadGroundTruth(in.gt_source);
    in.tracks = ReadTracks(in.tracks_source);
    return EvaluateSequence(in);
  }
};

TEST_F(ReferenceSequences, TudCampusMatchesTrackEval) { ExpectMatches(Load("TUD-Campus"), kCampus); }

TEST_F(ReferenceSequences, TudStadtmitteMatchesTrackEval) {
  ExpectMatches(Load("TUD-Stadtmitte"), kStadtmitte);
}

TEST_F(ReferenceSequences, CombinedSequencesMatchTrackEval) {
  const auto overall = CombineSequences({Load("TUD-Campus"), Load("TUD-Stadtmitte")});
  EXPECT_EQ(overall.name, "OVERALL");
  ExpectMatches(overall, kOverall);
}

}  // namespace
}  // namespace skytrack::eval
