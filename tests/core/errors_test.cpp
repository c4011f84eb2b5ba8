// Every project exception maps to its documented kind and exit code (core/errors.hpp, docs/cli.md),
// and anything that is not a synergy::Error is an internal error.
#include <synergy/core/errors.hpp>

#include <exception>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/chain.hpp>
#include <synergy/archive/hdf5.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/search/engine.hpp>

namespace synergy {
namespace {

void expect_kind(const std::exception& e, ErrorKind kind, int code, const char* name) {
  EXPECT_EQ(error_kind(e), kind) << e.what();
  EXPECT_EQ(exit_code(error_kind(e)), code) << e.what();
  EXPECT_EQ(error_kind_name(error_kind(e)), name) << e.what();
}

template <typename E>
void expect_thrown_kind(const E& e, ErrorKind kind) {
  EXPECT_EQ(error_kind(std::make_exception_ptr(e)), kind) << e.what();
}

TEST(Errors, EveryProjectExceptionHasItsDocumentedKind) {
  expect_kind(InputError("bad"), ErrorKind::Input, 2, "input");
  expect_kind(Failure("failed"), ErrorKind::Failure, 1, "failure");
  expect_kind(InternalError("broken"), ErrorKind::Internal, 3, "internal");
  expect_kind(io::IoError("f.csv:3: bad number"), ErrorKind::Input, 2, "input");
  expect_kind(io::WriteError("f.csv: write failed: No space left on device"), ErrorKind::Failure, 1, "failure");
  expect_kind(archive::h5::Hdf5Error("a.h5:/runs: missing group"), ErrorKind::Input, 2, "input");
  expect_kind(ChainError("arm.chain:3: bad axis"), ErrorKind::Input, 2, "input");
  expect_kind(search::Stopped(), ErrorKind::Failure, 1, "failure");
  for (const ErrorKind k : {ErrorKind::Input, ErrorKind::Failure, ErrorKind::Internal}) {
    EXPECT_EQ(Error(k, "x").kind(), k);
    EXPECT_EQ(error_kind(Error(k, "x")), k);
  }
}

TEST(Errors, TheKindSurvivesAnExceptionPointer) {
  expect_thrown_kind(InputError("bad"), ErrorKind::Input);
  expect_thrown_kind(io::WriteError("disk full"), ErrorKind::Failure);
  expect_thrown_kind(io::IoError("unreadable"), ErrorKind::Input);
  expect_thrown_kind(search::Stopped(), ErrorKind::Failure);
  expect_thrown_kind(std::invalid_argument("bare"), ErrorKind::Internal);
  EXPECT_EQ(error_kind(std::make_exception_ptr(42)), ErrorKind::Internal);
  EXPECT_EQ(error_kind(std::exception_ptr()), ErrorKind::Internal);
}

TEST(Errors, CaughtThroughTheirBasesTheyKeepTheirKind) {
  // A WriteError caught as an IoError (or as any Error) is still a failure, not bad input.
  try {
    throw io::WriteError("out.csv: write failed");
  } catch (const io::IoError& e) {
    EXPECT_EQ(error_kind(e), ErrorKind::Failure);
  }
  try {
    throw search::Stopped();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Failure);
  }
  try {
    throw ChainError("arm.chain: missing 'end_effector offset X Y Z'");
  } catch (const InputError& e) {
    EXPECT_EQ(error_kind(e), ErrorKind::Input);
  }
}

TEST(Errors, WhatEscapedTheLibrarysChecksIsInternal) {
  // The library throws InputError for bad input: a bare std::invalid_argument is a bug.
  expect_kind(std::invalid_argument("bare"), ErrorKind::Internal, 3, "internal");
  expect_kind(std::runtime_error("bare"), ErrorKind::Internal, 3, "internal");
  expect_kind(std::logic_error("invariant"), ErrorKind::Internal, 3, "internal");
  expect_kind(std::out_of_range("index"), ErrorKind::Internal, 3, "internal");
  expect_kind(std::bad_alloc(), ErrorKind::Internal, 3, "internal");
}

}  // namespace
}  // namespace synergy
