#pragma once
// Checks that a module config rejects a value with a configuration error naming the key.

#include <string>

#include <gtest/gtest.h>

#include "footfall/core/error.hpp"

namespace footfall::test {

/// `config.validate()` must throw Error(Config) whose message contains `key`.
template <class Config>
void expectConfigErrorNaming(const Config& config, const std::string& key) {
  try {
    config.validate();
    ADD_FAILURE() << key << " out of range must be rejected";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Config) << e.what();
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

}  // namespace footfall::test
