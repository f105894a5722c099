// The deck fuzz test of CI: 600 mutants of the example decks, each read or
// refused with an error naming its file; none crashes, hangs or fails with
// anything but a deck error. (tests/validation runs 10,000.)
#include <tests/studies/deck_mutations.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <iostream>

TEST(DeckFuzz, SixHundredMutantsOfTheExampleDecksReadOrAreRefusedCleanly)
{
  const auto folder   = study_test::fresh_dir("deck_fuzz");
  const auto outcomes = deck_fuzz::read_mutants(DEMFEM_SOURCE_DIR, folder, 600, 1);
  std::cout << deck_fuzz::report(outcomes) << "\n";
  EXPECT_EQ(outcomes.read + outcomes.refused, 600u);
  for (const auto &u : outcomes.unclean)
    ADD_FAILURE() << u;
  // most mutations are errors a deck must not get past
  EXPECT_GT(outcomes.refused, 300u);
}
