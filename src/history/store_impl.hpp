#pragma once
// The store's connection, shared by its writing (store.cpp) and reading (store_read.cpp).

#include "history/sqlite_db.hpp"
#include "plumb/history/store.hpp"

namespace plumb::history {

struct Store::Impl {
  Impl(const std::string& path, int flags) : db(path, flags) {}
  Db db;
};

}  // namespace plumb::history
