// The deck fuzz test of CI: 600 mutants of the example decks, each read or
// refused with an error naming its file; none crashes, hangs or fails with
// anything but a deck error. (tests/validation runs 10,000.)
#include <tests/studies/deck_mutations.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

TEST(DeckFuzz, SixHundredMutantsOfTheExampleDecksReadOrAreRefusedCleanly)
{
  const auto outcomes = deck_fuzz::expect_mutants_read_or_refused(DEMFEM_SOURCE_DIR,
                                                                  study_test::fresh_dir("deck_fuzz"), 600, 1);
  // most mutations are errors a deck must not get past
  EXPECT_GT(outcomes.refused, 300u);
}
