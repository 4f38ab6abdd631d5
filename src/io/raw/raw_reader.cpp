// The streaming reader for Prophesee RAW files: header, then one decoder over fixed-size chunks.

#include <fmt/format.h>

#include "../reader_impl.hpp"
#include "ergbd/io/raw/evt2.hpp"
#include "ergbd/io/raw/evt21.hpp"
#include "ergbd/io/raw/evt3.hpp"
#include "header.hpp"

namespace ergbd::detail {
namespace {

template <class Decoder>
class RawReader final : public EventReader {
public:
    RawReader(std::unique_ptr<ByteSource> source, RecordingInfo info, Decoder decoder, const raw::WordTypeNames& names,
              std::function<void(const InputError&)> on_bad_word)
        : source_(std::move(source)),
          decoder_(std::move(decoder)),
          names_(names),
          on_bad_word_(std::move(on_bad_word)) {
        info_ = std::move(info);
        source_->seek(info_.data_offset);
    }

    bool read(EventBatch& batch, std::size_t max_cd_events) override {
        batch.clear();
        if (done_) {
            if (error_.pending()) error_.raise();
            return false;
        }
        // At most max_cd_events: the decoder stops while a whole word's events still fit (12 for EVT 3.0).
        batch.cd.resize(std::max(batch_capacity(max_cd_events), Decoder::kMaxEventsPerWord));
        raw::DecodeTarget target{batch.cd.data(), batch.cd.size(), 0, &batch.triggers};
        while (!done_) {
            if (chunk_.empty()) {
                chunk_ = source_->next(kChunkBytes);
                if (chunk_.empty()) {
                    done_ = true;
                    break;
                }
            }
            const std::size_t used = decoder_.decode(chunk_, target);
            chunk_ = chunk_.subspan(used);
            if (const auto& problem = decoder_.problem()) {
                InputError error(source_->name(), info_.data_offset + problem->byte_offset, problem->message);
                if (on_bad_word_ && chunk_.size() >= Decoder::kWordBytes) {
                    on_bad_word_(error);
                    decoder_.skip_refused_word(Decoder::kWordBytes);
                    chunk_ = chunk_.subspan(Decoder::kWordBytes);
                    ++skipped_words_;
                    continue;
                }
                error_.set(std::move(error));
                done_ = true;
            } else if (!chunk_.empty() && chunk_.size() < Decoder::kWordBytes) {
                // Chunks hold whole words, so a partial word can only be the end of the file.
                truncated_tail_ = chunk_.size();
                error_.set(
                    InputError(source_->name(), info_.data_offset + decoder_.bytes_consumed(),
                               fmt::format("the file is truncated: it ends with {} byte(s) of a {}-byte {} word",
                                           chunk_.size(), Decoder::kWordBytes, format_description(info_.format))));
                done_ = true;
            } else if (used == 0 && !chunk_.empty()) {
                break;  // the batch is full
            }
        }
        batch.cd.resize(target.cd_count);
        if (batch.empty() && error_.pending()) error_.raise();
        return !batch.empty();
    }

    [[nodiscard]] ReaderStats stats() const override {
        ReaderStats s;
        const raw::WordCounts& c = decoder_.counts();
        for (std::size_t type = 0; type < c.by_type.size(); ++type) {
            if (c.by_type[type] == 0) continue;
            if (names_[type] != nullptr) {
                s.words_by_type.emplace_back(names_[type], c.by_type[type]);
            } else {
                s.words_by_type.emplace_back(fmt::format("unknown type {:#x}", type), c.by_type[type]);
                s.unknown_words += c.by_type[type];
            }
        }
        s.words_before_time_base = c.before_time_base;
        s.time_high_loops = c.time_high_loops;
        s.truncated_tail_bytes = truncated_tail_;
        s.skipped_words = skipped_words_;
        return s;
    }

    [[nodiscard]] std::uint64_t bytes_consumed() const override {
        return info_.data_offset + decoder_.bytes_consumed();
    }

private:
    std::unique_ptr<ByteSource> source_;
    Decoder decoder_;
    const raw::WordTypeNames& names_;
    std::span<const std::uint8_t> chunk_;
    bool done_ = false;
    std::uint64_t truncated_tail_ = 0;
    std::function<void(const InputError&)> on_bad_word_;
    std::uint64_t skipped_words_ = 0;
    DeferredError error_;
};

}  // namespace

std::unique_ptr<EventReader> make_raw_reader(std::unique_ptr<ByteSource> source, std::span<const std::uint8_t> prefix,
                                             const ReaderOptions& options) {
    RecordingInfo info;
    info.path = source->name();
    info.size_bytes = source->size();
    raw::RawHeader header;
    const bool forced = options.format.has_value();
    if (forced && !(prefix.size() >= 2 && prefix[0] == '%' && prefix[1] == ' ')) {
        header.format = options.format;  // headerless EVT data, as the user says
    } else {
        header = raw::parse_raw_header(prefix, info.path);
    }
    if (forced) {
        header.format = options.format;
        header.format_source = "--input-format";
    }
    if (!header.format) {
        throw InputError(info.path, std::nullopt,
                         "the RAW header does not say which EVT format follows (no '% format' or '% evt' line, and "
                         "no known camera): pass --input-format evt2|evt21|evt3");
    }
    info.format = *header.format;
    info.format_source = header.format_source;
    info.header = header.text.fields;
    info.data_offset = header.text.data_offset;
    info.geometry = header.geometry;
    info.geometry_source = header.geometry.known() ? header.geometry_source : "unknown";
    if (options.geometry) {
        info.geometry = *options.geometry;
        info.geometry_source = "--geometry";
    }
    if (info.geometry.known() &&
        (info.geometry.width > raw::kMaxEvtCoordinate || info.geometry.height > raw::kMaxEvtCoordinate)) {
        throw InputError(
            info.path, std::nullopt,
            fmt::format("geometry {} is beyond what EVT formats address (2048x2048)", info.geometry.str()));
    }
    const Geometry g = info.geometry;
    switch (info.format) {
        case EventFormat::Evt2:
            return std::make_unique<RawReader<raw::evt2::Decoder>>(std::move(source), std::move(info),
                                                                   raw::evt2::Decoder(g), raw::evt2::kWordTypeNames,
                                                                   options.on_bad_word);
        case EventFormat::Evt21:
            return std::make_unique<RawReader<raw::evt21::Decoder>>(std::move(source), std::move(info),
                                                                    raw::evt21::Decoder(g, header.evt21_legacy_order),
                                                                    raw::evt21::kWordTypeNames, options.on_bad_word);
        case EventFormat::Evt3:
            return std::make_unique<RawReader<raw::evt3::Decoder>>(std::move(source), std::move(info),
                                                                   raw::evt3::Decoder(g), raw::evt3::kWordTypeNames,
                                                                   options.on_bad_word);
        default:
            break;
    }
    throw InputError(info.path, std::nullopt, "not a RAW format");
}

}  // namespace ergbd::detail
