#pragma once
// Table-driven JSON codecs for the config structs: one table per struct gives the key, the comment,
// the reader (type and range checks, with the JSON path in every error) and the writer, so parsing,
// printing and the commented defaults cannot drift apart.

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace citylod::config::detail
{

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

// Thrown inside the config module only; parse_run_config turns it into a Status.
struct ConfigError
{
    std::string path;  // RFC 6901 pointer, "" for the document itself
    std::string message;
};

[[noreturn]] void fail(const std::string& path, std::string message);

[[nodiscard]] std::string child_path(const std::string& path, std::string_view key);
[[nodiscard]] std::string child_path(const std::string& path, std::size_t index);
[[nodiscard]] std::string type_name(const Json& value);
[[nodiscard]] bool is_comment_key(std::string_view key);
// "; did you mean 'x'?" for the closest of \p candidates within two edits (three for keys of six
// characters or more), else "".
[[nodiscard]] std::string suggestion(std::string_view key,
                                     const std::vector<std::string>& candidates);

template <class T>
struct Codec
{
    std::function<T(const Json& value, const std::string& path)> read;
    std::function<OrderedJson(const T& value, bool comments)> write;
};

// A check returns an empty string when the value is fine, else the problem ("must be >= 1").
template <class T>
using Check = std::function<std::string(const T&)>;

[[nodiscard]] Codec<bool> boolean();
[[nodiscard]] Codec<int> integer(Check<int> check = {});
[[nodiscard]] Codec<std::size_t> count(Check<std::size_t> check = {});
[[nodiscard]] Codec<double> number(Check<double> check = {});
[[nodiscard]] Codec<std::string> text(Check<std::string> check = {});

template <class E>
struct EnumName
{
    E value;
    const char* name;
};

template <class E>
[[nodiscard]] Codec<E> enumeration(std::vector<EnumName<E>> names)
{
    Codec<E> codec;
    codec.read = [names](const Json& value, const std::string& path)
    {
        std::string list;
        for (const auto& entry : names)
        {
            list += (list.empty() ? "" : ", ") + std::string(entry.name);
        }
        if (!value.is_string())
        {
            fail(path, "expected one of " + list + ", got " + type_name(value));
        }
        const auto& given = value.get_ref<const std::string&>();
        for (const auto& entry : names)
        {
            if (given == entry.name)
            {
                return entry.value;
            }
        }
        fail(path, "must be one of " + list + ", got '" + given + "'");
    };
    codec.write = [names](const E& value, bool)
    {
        for (const auto& entry : names)
        {
            if (entry.value == value)
            {
                return OrderedJson(entry.name);
            }
        }
        return OrderedJson();
    };
    return codec;
}

// The fields of struct S, in the order they are printed.
template <class S>
class ObjectCodec
{
public:
    template <class T>
    ObjectCodec& field(std::string key, T S::*member, Codec<T> codec, std::string comment)
    {
        Field entry;
        entry.key = std::move(key);
        entry.comment = std::move(comment);
        entry.read = [member, codec](const Json& value, const std::string& path, S& out)
        { out.*member = codec.read(value, path); };
        entry.write = [member, codec](const S& in, bool comments)
        { return codec.write(in.*member, comments); };
        fields_.push_back(std::move(entry));
        return *this;
    }

    // Cross-field checks after every field is read (e.g. the core's validate()).
    ObjectCodec& validate(std::function<void(const S&, const std::string& path)> check)
    {
        validate_ = std::move(check);
        return *this;
    }

    void read(const Json& object, const std::string& path, S& out) const
    {
        if (!object.is_object())
        {
            fail(path, "expected an object, got " + type_name(object));
        }
        for (const auto& [key, value] : object.items())
        {
            if (is_comment_key(key))
            {
                continue;
            }
            const Field* found = nullptr;
            for (const Field& entry : fields_)
            {
                if (entry.key == key)
                {
                    found = &entry;
                    break;
                }
            }
            if (found == nullptr)
            {
                fail(child_path(path, key), "unknown key" + suggestion(key, keys()));
            }
            found->read(value, child_path(path, key), out);
        }
        if (validate_)
        {
            validate_(out, path);
        }
    }

    [[nodiscard]] OrderedJson write(const S& in, bool comments) const
    {
        OrderedJson object = OrderedJson::object();
        for (const Field& entry : fields_)
        {
            if (comments && !entry.comment.empty())
            {
                object["//" + entry.key] = entry.comment;
            }
            object[entry.key] = entry.write(in, comments);
        }
        return object;
    }

    [[nodiscard]] std::vector<std::string> keys() const
    {
        std::vector<std::string> names;
        for (const Field& entry : fields_)
        {
            names.push_back(entry.key);
        }
        return names;
    }

    // The codec of a nested object of this type (missing keys keep \p defaults).
    [[nodiscard]] Codec<S> codec(S defaults = S{}) const
    {
        ObjectCodec self = *this;
        Codec<S> result;
        result.read = [self, defaults](const Json& value, const std::string& path)
        {
            S out = defaults;
            self.read(value, path, out);
            return out;
        };
        result.write = [self](const S& value, bool comments)
        { return self.write(value, comments); };
        return result;
    }

private:
    struct Field
    {
        std::string key;
        std::string comment;
        std::function<void(const Json&, const std::string&, S&)> read;
        std::function<OrderedJson(const S&, bool)> write;
    };
    std::vector<Field> fields_;
    std::function<void(const S&, const std::string&)> validate_;
};

}  // namespace citylod::config::detail
