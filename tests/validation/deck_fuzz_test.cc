// The deck fuzz test at length: 10,000 mutants of the example decks (other
// mutants than CI's: another seed), each read or refused with an error naming
// its file.
#include <tests/studies/deck_mutations.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <iostream>

TEST(DeckFuzz, TenThousandMutantsOfTheExampleDecksReadOrAreRefusedCleanly)
{
  const auto folder   = study_test::fresh_dir("deck_fuzz_long");
  const auto outcomes = deck_fuzz::read_mutants(DEMFEM_SOURCE_DIR, folder, 10000, 2);
  std::cout << deck_fuzz::report(outcomes) << "\n";
  EXPECT_EQ(outcomes.read + outcomes.refused, 10000u);
  for (const auto &u : outcomes.unclean)
    ADD_FAILURE() << u;
}
