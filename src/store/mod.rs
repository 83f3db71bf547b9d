//! Storage: the only module that writes SQL (sqlx, SQLite in WAL mode).
