// The deck fuzz test at length: 10,000 mutants of the example decks (other
// mutants than CI's: another seed), each read or refused with an error naming
// its file.
#include <tests/studies/deck_mutations.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

TEST(DeckFuzz, TenThousandMutantsOfTheExampleDecksReadOrAreRefusedCleanly)
{
  deck_fuzz::expect_mutants_read_or_refused(DEMFEM_SOURCE_DIR, study_test::fresh_dir("deck_fuzz_long"), 10000,
                                            2);
}
